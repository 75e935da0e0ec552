use super::*;
use crate::material::SMOOTH_ROUGHNESS;

fn dielectric(roughness: f32, ior: f32, thin: bool) -> Shading {
    Shading {
        base: Vec3::ONE,
        metallic: 0.0,
        roughness,
        emission: Vec3::ZERO,
        transmission: 1.0,
        ior,
        thin,
        sigma_a: Vec3::ZERO,
    }
}

fn dir(theta_deg: f32) -> Vec3 {
    let t = theta_deg.to_radians();
    Vec3::new(t.sin(), 0.0, t.cos())
}

#[test]
fn fresnel_limits() {
    assert!((fresnel_dielectric(1.0, 1.5) - 0.04).abs() < 1e-4);
    assert_eq!(fresnel_dielectric(0.7, 1.0), 0.0);
    assert_eq!(fresnel_dielectric(0.1, 1.0 / 1.5), 1.0);
    assert!((fresnel_schlick(Vec3::splat(0.04), 1.0).x - 0.04).abs() < 1e-6);
}

#[test]
fn refraction_obeys_snell() {
    let n = Vec3::Y;
    let wo = Vec3::new(0.6, 0.8, 0.0);
    let t = refract(wo, n, 1.5).unwrap();
    let sin_i = 0.6;
    let sin_t = t.x.abs();
    assert!((sin_i - 1.5 * sin_t).abs() < 1e-5 && t.y < 0.0);
    assert!(refract(Vec3::new(0.9, 0.436, 0.0).normalize(), n, 1.0 / 1.5).is_none());
}

#[test]
fn lambert_sampling_weight_is_albedo() {
    let sh = Shading {
        base: Vec3::splat(0.8),
        metallic: 0.0,
        roughness: 1.0,
        emission: Vec3::ZERO,
        transmission: 0.0,
        ior: 1.0,
        thin: false,
        sigma_a: Vec3::ZERO,
    };
    let bsdf = Bsdf::new(&sh, Vec3::Z, Vec3::new(0.3, 0.0, 0.95).normalize(), true);
    let mut rng = Rng::for_sample(1, 2, 3);
    for _ in 0..100 {
        let s = bsdf.sample(Vec3::new(0.3, 0.0, 0.95).normalize(), &mut rng).unwrap();
        assert!((s.weight - Vec3::splat(0.8)).abs().max_element() < 1e-4, "{:?}", s.weight);
    }
}

#[test]
fn delta_only_for_truly_delta_configurations() {
    let wo = dir(30.0);
    let is_delta = |sh: &Shading| Bsdf::new(sh, Vec3::Z, wo, true).is_delta();
    assert!(is_delta(&dielectric(0.0, 1.5, false)));
    assert!(is_delta(&dielectric(SMOOTH_ROUGHNESS * 0.5, 1.5, true)));
    // Index-matched: nothing bends, whatever the roughness.
    assert!(is_delta(&dielectric(0.5, 1.0, false)));
    assert!(!is_delta(&dielectric(0.3, 1.5, false)));
    assert!(!is_delta(&dielectric(0.3, 1.5, true)));
    assert!(!is_delta(&Shading { transmission: 0.5, ..dielectric(0.0, 1.5, false) }));
    assert!(Bsdf::new(&dielectric(0.3, 1.5, false), Vec3::Z, wo, true).transmits());
    assert!(!Bsdf::new(&dielectric(0.3, 1.5, true), Vec3::Z, wo, true).transmits());
}

#[test]
fn rough_dielectric_is_reciprocal_up_to_eta_squared() {
    // Reflection is symmetric; the (unscaled) BTDF obeys f(wo, wi) = eta² f(wi, wo) with
    // eta = n_far / n_viewer, the relation of a throughput-carrying BTDF.
    let sh = dielectric(0.4, 1.5, false);
    for (a, b) in [(20.0, -170.0), (50.0, -150.0), (10.0, -200.0), (70.0, 40.0), (-30.0, 60.0)] {
        let (wo, wi) = (dir(a), dir(b));
        let out = Bsdf::new(&sh, Vec3::Z, wo, true);
        let (f, _) = out.eval(wo, wi);
        let f = f.x / wi.z.abs();
        let back = if wi.z < 0.0 { Bsdf::new(&sh, Vec3::NEG_Z, wi, false) } else { Bsdf::new(&sh, Vec3::Z, wi, true) };
        let (g, _) = back.eval(wi, wo);
        let g = g.x / wo.z.abs();
        let want = if wi.z < 0.0 { 1.5 * 1.5 * g } else { g };
        assert!(f > 0.0 && (f - want).abs() <= 1e-3 * want, "{a} {b}: {f} vs {want}");
    }
}

#[test]
fn total_internal_reflection_from_inside() {
    // Past the critical angle (41.8° for 1.5) with a narrow lobe, nearly every microfacet
    // reflects all: samples stay inside and transmission evaluates to zero there.
    let sh = dielectric(0.1, 1.5, false);
    let wo = dir(75.0);
    let bsdf = Bsdf::new(&sh, Vec3::Z, wo, false);
    let mut rng = Rng::for_sample(3, 1, 4);
    let (mut inside, mut n) = (0, 0);
    for _ in 0..2000 {
        if let Some(s) = bsdf.sample(wo, &mut rng) {
            n += 1;
            inside += usize::from(!s.transmitted);
            assert!(s.weight.is_finite() && s.pdf > 0.0);
        }
    }
    assert!(inside as f32 > 0.99 * n as f32, "{inside} of {n}");
    // Straight transmission along the mirror-refraction direction does not exist here.
    assert_eq!(bsdf.eval(wo, dir(180.0 + 30.0)).0, Vec3::ZERO);
}

#[test]
fn degenerate_inputs_give_nothing_rather_than_nan() {
    let mut rng = Rng::for_sample(9, 9, 9);
    for (sh, outside) in [
        (dielectric(0.3, 1.5, false), true),
        (dielectric(0.3, 1.5, false), false),
        (dielectric(0.3, 1.5, true), true),
        (dielectric(1.0, 1.0005, false), true),
        (dielectric(0.3, 1.5, false), true),
    ] {
        for wo in [Vec3::X, Vec3::new(1.0, 0.0, -1e-7), Vec3::NEG_Z, Vec3::splat(f32::NAN), dir(89.999)] {
            let bsdf = Bsdf::new(&sh, Vec3::Z, wo, outside);
            for wi in [Vec3::NEG_Z, Vec3::Z, Vec3::X, -wo, Vec3::splat(f32::NAN), dir(-90.0)] {
                let (f, pdf) = bsdf.eval(wo, wi);
                assert!(f.is_finite() && pdf.is_finite() && pdf >= 0.0, "{wo} {wi}: {f} {pdf}");
            }
            for _ in 0..64 {
                if let Some(s) = bsdf.sample(wo, &mut rng) {
                    assert!(s.weight.is_finite() && s.pdf.is_finite() && s.wi.is_finite(), "{wo}: {s:?}");
                }
            }
        }
    }
    // wi == -wo through an index-matched interface: the half vector vanishes.
    let bsdf = Bsdf::new(&dielectric(0.5, 1.0, false), Vec3::Z, dir(20.0), true);
    assert_eq!(bsdf.eval(dir(20.0), -dir(20.0)), (Vec3::ZERO, 0.0));
}

#[test]
fn thin_rough_transmission_goes_straight_through() {
    let sh = dielectric(0.5, 1.5, true);
    let wo = dir(40.0);
    let bsdf = Bsdf::new(&sh, Vec3::Z, wo, true);
    let mut rng = Rng::for_sample(5, 6, 7);
    let (mut through, mut spread) = (0, 0);
    for _ in 0..1000 {
        let Some(s) = bsdf.sample(wo, &mut rng) else { continue };
        if s.transmitted {
            assert!((s.wi + wo).length() < 1e-6 && s.pdf == 0.0 && s.weight == Vec3::ONE);
            through += 1;
        } else {
            assert!(s.wi.z > 0.0 && s.pdf > 0.0);
            spread += 1;
        }
    }
    assert!(through > 800 && spread > 10, "{through} {spread}");
}
