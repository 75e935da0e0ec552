//! Which frames of a range one shard renders (`--shard I/N`, `--shard auto`), and reading the
//! shard from a scheduler's environment (Slurm job arrays, Kubernetes Indexed Jobs).

use anyhow::{bail, Context};
use std::fmt;
use std::ops::Range;

/// How a range is split among shards.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, clap::ValueEnum, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum ShardOrder {
    /// Shard i renders the i-th of N consecutive blocks (sizes differ by at most one).
    #[default]
    Contiguous,
    /// Shard i renders frames A+i, A+i+N, ...: each shard's first frames spread over the
    /// whole clip, so a partial farm already previews all of it.
    Strided,
}

impl fmt::Display for ShardOrder {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            ShardOrder::Contiguous => "contiguous",
            ShardOrder::Strided => "strided",
        })
    }
}

/// Shard `index` of `count` (0-based, `index < count`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub struct Shard {
    /// This shard, 0-based.
    pub index: u32,
    /// How many shards the range is split into (at least 1).
    pub count: u32,
}

impl Shard {
    /// The whole range on one machine.
    pub const ALL: Shard = Shard { index: 0, count: 1 };

    /// A checked shard.
    ///
    /// # Errors
    /// `count` 0, or `index >= count`.
    pub fn new(index: u32, count: u32) -> anyhow::Result<Shard> {
        if count == 0 {
            bail!("shard count must be at least 1");
        }
        if index >= count {
            bail!("shard index {index} is not below the shard count {count} (indices run 0..{count})");
        }
        Ok(Shard { index, count })
    }

    /// The frames of `range` this shard renders, in increasing order. Over all `count` shards
    /// every frame appears exactly once.
    pub fn frames(&self, range: &Range<u32>, order: ShardOrder) -> Vec<u32> {
        let (n, i, c) = (u64::from(range.end - range.start), u64::from(self.index), u64::from(self.count));
        match order {
            ShardOrder::Contiguous => {
                // Block boundaries at floor(k * n / c): sizes differ by at most one.
                let lo = range.start + (i * n / c) as u32;
                let hi = range.start + ((i + 1) * n / c) as u32;
                (lo..hi).collect()
            }
            ShardOrder::Strided => {
                (range.start..range.end).skip(self.index as usize).step_by(self.count as usize).collect()
            }
        }
    }
}

impl fmt::Display for Shard {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}/{}", self.index, self.count)
    }
}

/// Parses `--shard`: `I/N`, or `auto` (from the environment, see [`from_env`]).
///
/// # Errors
/// Malformed text, `N` 0, `I >= N`, or for `auto` what [`from_env`] refuses.
pub fn parse(text: &str, count_flag: Option<u32>, env: &dyn Fn(&str) -> Option<String>) -> anyhow::Result<Shard> {
    if text.eq_ignore_ascii_case("auto") {
        return from_env(count_flag, env);
    }
    let bad = || format!("--shard {text:?} is not I/N (for example 0/4) or auto");
    let (i, n) = text.split_once('/').with_context(bad)?;
    let index: u32 = i.trim().parse().map_err(|_| anyhow::anyhow!(bad()))?;
    let count: u32 = n.trim().parse().map_err(|_| anyhow::anyhow!(bad()))?;
    if count_flag.is_some_and(|c| c != count) {
        bail!("--shard {text} and --shard-count {} disagree", count_flag.unwrap_or_default());
    }
    Shard::new(index, count).map_err(|e| anyhow::anyhow!("--shard {text}: {e}"))
}

/// A variable of the environment as a number, or a clear error naming it.
fn number(env: &dyn Fn(&str) -> Option<String>, name: &str) -> anyhow::Result<Option<u32>> {
    match env(name) {
        None => Ok(None),
        Some(v) => match v.trim().parse::<u32>() {
            Ok(n) => Ok(Some(n)),
            Err(_) => bail!("{name}={v:?} is not a non-negative whole number"),
        },
    }
}

/// The shard a scheduler gave this process.
///
/// - Slurm job arrays: `SLURM_ARRAY_TASK_ID` with `SLURM_ARRAY_TASK_COUNT`, or with
///   `SLURM_ARRAY_TASK_MIN`/`SLURM_ARRAY_TASK_MAX` (and `SLURM_ARRAY_TASK_STEP`, default 1):
///   the shard is the task's position in the array.
/// - Kubernetes Indexed Jobs: `JOB_COMPLETION_INDEX`, with the count from `--shard-count`
///   (the Job's `completions`; Kubernetes does not put it in the environment).
///
/// `count_flag` (`--shard-count`) must agree with Slurm's count when both are known.
///
/// # Errors
/// Neither scheduler's variables set, both set, non-numeric values, a count of 0, an index
/// not below the count, a task id outside MIN..=MAX or off the STEP grid, or Kubernetes
/// without `--shard-count`.
pub fn from_env(count_flag: Option<u32>, env: &dyn Fn(&str) -> Option<String>) -> anyhow::Result<Shard> {
    let slurm = number(env, "SLURM_ARRAY_TASK_ID")?;
    let k8s = number(env, "JOB_COMPLETION_INDEX")?;
    let shard = match (slurm, k8s) {
        (None, None) => bail!(
            "--shard auto: neither SLURM_ARRAY_TASK_ID (a Slurm job array) nor JOB_COMPLETION_INDEX \
             (a Kubernetes Indexed Job) is set; give --shard I/N"
        ),
        (Some(_), Some(_)) => {
            bail!("--shard auto: both SLURM_ARRAY_TASK_ID and JOB_COMPLETION_INDEX are set; give --shard I/N")
        }
        (Some(id), None) => slurm_shard(id, count_flag, env)?,
        (None, Some(index)) => {
            let count = count_flag.context(
                "--shard auto under Kubernetes (JOB_COMPLETION_INDEX) needs --shard-count N (the Job's completions)",
            )?;
            Shard::new(index, count).map_err(|e| anyhow::anyhow!("--shard auto (JOB_COMPLETION_INDEX): {e}"))?
        }
    };
    Ok(shard)
}

fn slurm_shard(id: u32, count_flag: Option<u32>, env: &dyn Fn(&str) -> Option<String>) -> anyhow::Result<Shard> {
    let min = number(env, "SLURM_ARRAY_TASK_MIN")?;
    let max = number(env, "SLURM_ARRAY_TASK_MAX")?;
    let step = number(env, "SLURM_ARRAY_TASK_STEP")?.unwrap_or(1);
    let listed = number(env, "SLURM_ARRAY_TASK_COUNT")?;
    if step == 0 {
        bail!("SLURM_ARRAY_TASK_STEP=0 is not a step");
    }
    let (index, from_range) = match (min, max) {
        (Some(min), Some(max)) => {
            if min > max || id < min || id > max {
                bail!("SLURM_ARRAY_TASK_ID={id} is outside SLURM_ARRAY_TASK_MIN..=MAX ({min}..={max})");
            }
            if !(id - min).is_multiple_of(step) {
                bail!("SLURM_ARRAY_TASK_ID={id} is not on the array's step {step} from {min}");
            }
            ((id - min) / step, Some((max - min) / step + 1))
        }
        (None, None) => (id, None),
        _ => bail!("SLURM_ARRAY_TASK_MIN and SLURM_ARRAY_TASK_MAX must be set together"),
    };
    let count = match (listed, from_range, count_flag) {
        (Some(a), Some(b), _) if a != b => {
            bail!("SLURM_ARRAY_TASK_COUNT={a} disagrees with SLURM_ARRAY_TASK_MIN..=MAX (step {step}): {b} tasks")
        }
        (Some(a), _, _) | (None, Some(a), _) => a,
        (None, None, Some(c)) => c,
        (None, None, None) => bail!(
            "--shard auto under Slurm needs SLURM_ARRAY_TASK_COUNT or SLURM_ARRAY_TASK_MIN/MAX \
             (set by sbatch --array), or --shard-count N"
        ),
    };
    if let Some(c) = count_flag.filter(|&c| c != count) {
        bail!("--shard-count {c} disagrees with the Slurm array's {count} tasks");
    }
    Shard::new(index, count).map_err(|e| anyhow::anyhow!("--shard auto (SLURM_ARRAY_TASK_ID): {e}"))
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::collections::HashMap;

    fn env_of(pairs: &[(&str, &str)]) -> impl Fn(&str) -> Option<String> {
        let map: HashMap<String, String> = pairs.iter().map(|(k, v)| ((*k).to_string(), (*v).to_string())).collect();
        move |k: &str| map.get(k).cloned()
    }

    fn auto(pairs: &[(&str, &str)], count: Option<u32>) -> anyhow::Result<Shard> {
        parse("auto", count, &env_of(pairs))
    }

    #[test]
    fn every_frame_exactly_once_for_both_orders() {
        for range in [0..12, 3..4, 5..22, 0..1, 7..8, 1..101, 10..13] {
            for count in 1..=7 {
                for order in [ShardOrder::Contiguous, ShardOrder::Strided] {
                    let mut all: Vec<u32> =
                        (0..count).flat_map(|i| Shard::new(i, count).expect("shard").frames(&range, order)).collect();
                    all.sort_unstable();
                    assert_eq!(all, range.clone().collect::<Vec<_>>(), "{range:?} {count} {order}");
                }
            }
        }
    }

    #[test]
    fn contiguous_blocks_are_consecutive_and_balanced_strided_interleave() {
        let range = 0..10;
        let blocks: Vec<Vec<u32>> =
            (0..3).map(|i| Shard::new(i, 3).expect("shard").frames(&range, ShardOrder::Contiguous)).collect();
        assert_eq!(blocks, vec![vec![0, 1, 2], vec![3, 4, 5], vec![6, 7, 8, 9]]);
        let strided = Shard::new(1, 3).expect("shard").frames(&range, ShardOrder::Strided);
        assert_eq!(strided, vec![1, 4, 7]);
        // More shards than frames: some shards get nothing, none gets a frame twice.
        assert!(Shard::new(4, 7).expect("shard").frames(&(0..3), ShardOrder::Strided).is_empty());
    }

    #[test]
    fn explicit_shards_parse_and_bad_ones_are_refused() {
        let none = env_of(&[]);
        assert_eq!(parse("2/5", None, &none).expect("ok"), Shard { index: 2, count: 5 });
        assert_eq!(parse(" 0 / 1 ", None, &none).expect("ok"), Shard::ALL);
        for bad in ["5/5", "6/5", "0/0", "a/3", "1", "-1/3", "1/3/4", ""] {
            assert!(parse(bad, None, &none).is_err(), "{bad}");
        }
        assert!(parse("1/3", Some(4), &none).is_err(), "disagreeing --shard-count");
    }

    #[test]
    fn slurm_arrays_map_to_their_task_position() {
        let s = auto(&[("SLURM_ARRAY_TASK_ID", "3"), ("SLURM_ARRAY_TASK_COUNT", "8")], None).expect("ok");
        assert_eq!(s, Shard { index: 3, count: 8 });
        // --array=1-4: ids 1..=4 are shards 0..=3 of 4.
        let s =
            auto(&[("SLURM_ARRAY_TASK_ID", "1"), ("SLURM_ARRAY_TASK_MIN", "1"), ("SLURM_ARRAY_TASK_MAX", "4")], None);
        assert_eq!(s.expect("ok"), Shard { index: 0, count: 4 });
        // --array=10-20:5: ids 10, 15, 20.
        let e = [("SLURM_ARRAY_TASK_ID", "15"), ("SLURM_ARRAY_TASK_MIN", "10"), ("SLURM_ARRAY_TASK_MAX", "20")];
        let mut stepped = e.to_vec();
        stepped.push(("SLURM_ARRAY_TASK_STEP", "5"));
        assert_eq!(auto(&stepped, None).expect("ok"), Shard { index: 1, count: 3 });
        // Only an id: the count comes from --shard-count.
        assert_eq!(auto(&[("SLURM_ARRAY_TASK_ID", "2")], Some(3)).expect("ok"), Shard { index: 2, count: 3 });
    }

    #[test]
    fn slurm_mistakes_are_clear_errors() {
        let err = |pairs: &[(&str, &str)], count: Option<u32>| auto(pairs, count).expect_err("must fail").to_string();
        let m = err(&[("SLURM_ARRAY_TASK_ID", "8"), ("SLURM_ARRAY_TASK_COUNT", "8")], None);
        assert!(m.contains("not below the shard count 8"), "{m}");
        assert!(err(&[("SLURM_ARRAY_TASK_ID", "0"), ("SLURM_ARRAY_TASK_COUNT", "0")], None).contains("at least 1"));
        assert!(err(&[("SLURM_ARRAY_TASK_ID", "x")], None).contains("SLURM_ARRAY_TASK_ID=\"x\""));
        assert!(err(&[("SLURM_ARRAY_TASK_ID", "-2")], Some(3)).contains("not a non-negative whole number"));
        assert!(err(&[("SLURM_ARRAY_TASK_ID", "1")], None).contains("SLURM_ARRAY_TASK_COUNT"));
        let range = [("SLURM_ARRAY_TASK_ID", "9"), ("SLURM_ARRAY_TASK_MIN", "1"), ("SLURM_ARRAY_TASK_MAX", "4")];
        assert!(err(&range, None).contains("outside"));
        let only_min = [("SLURM_ARRAY_TASK_ID", "1"), ("SLURM_ARRAY_TASK_MIN", "1")];
        assert!(err(&only_min, None).contains("together"));
        let off_grid = [
            ("SLURM_ARRAY_TASK_ID", "11"),
            ("SLURM_ARRAY_TASK_MIN", "10"),
            ("SLURM_ARRAY_TASK_MAX", "20"),
            ("SLURM_ARRAY_TASK_STEP", "5"),
        ];
        assert!(err(&off_grid, None).contains("step 5"));
        let disagree = [("SLURM_ARRAY_TASK_ID", "1"), ("SLURM_ARRAY_TASK_COUNT", "4")];
        assert!(err(&disagree, Some(5)).contains("disagrees"));
    }

    #[test]
    fn kubernetes_indexed_jobs_need_the_count() {
        assert_eq!(auto(&[("JOB_COMPLETION_INDEX", "4")], Some(5)).expect("ok"), Shard { index: 4, count: 5 });
        let m = auto(&[("JOB_COMPLETION_INDEX", "4")], None).expect_err("no count").to_string();
        assert!(m.contains("--shard-count"), "{m}");
        assert!(auto(&[("JOB_COMPLETION_INDEX", "5")], Some(5)).is_err());
        assert!(auto(&[("JOB_COMPLETION_INDEX", "five")], Some(5)).is_err());
        assert!(auto(&[("JOB_COMPLETION_INDEX", "1")], Some(0)).is_err());
    }

    #[test]
    fn no_scheduler_or_two_schedulers_are_refused() {
        let m = auto(&[], Some(3)).expect_err("nothing set").to_string();
        assert!(m.contains("SLURM_ARRAY_TASK_ID") && m.contains("JOB_COMPLETION_INDEX"), "{m}");
        let both = [("SLURM_ARRAY_TASK_ID", "0"), ("SLURM_ARRAY_TASK_COUNT", "2"), ("JOB_COMPLETION_INDEX", "0")];
        assert!(auto(&both, Some(2)).expect_err("both").to_string().contains("both"));
    }
}
