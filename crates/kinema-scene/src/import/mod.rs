//! Strict glTF 2.0 import (.gltf with embedded or external buffers, .glb).
//!
//! Every value the file controls is checked before use; each failure is an
//! [`ImportError`] naming the file, the element and the problem. Fixable
//! oddities (weights not summing to 1, non-unit quaternions, missing
//! normals) are fixed and reported in [`Scene::warnings`].

mod accessor;
mod anim;
mod buffers;
mod draco;
mod extensions;
mod instancing;
pub use extensions::{extension_use, ExtensionUse, SUPPORTED_EXTENSIONS};
mod material;
mod mesh;
mod meshopt;
mod meshopt_decode;
pub use mesh::compute_normals;
mod nodes;
mod pointer;
mod precheck;
mod skinning;

use crate::error::{ImportError, Problem, Res};
use crate::model::Scene;
use std::cell::RefCell;
use std::path::{Path, PathBuf};

/// Limits that protect against hostile files.
#[derive(Clone, Debug)]
pub struct ImportOptions {
    /// The most bytes that declared sizes (buffers, accessors, images) may
    /// need; checked before allocating. Default 4 GiB.
    pub max_bytes: u64,
    /// The most keyframes one sampler may have. Default 10 million.
    pub max_keys: usize,
    /// The most nodes in the hierarchy. Default 1 million.
    pub max_nodes: usize,
    /// The most texels per image. Default 64 Mi.
    pub max_texels: u64,
    /// Which of the file's scenes to read (`--scene N`); `None`: the file's `scene`, else
    /// scene 0. An index the file does not have is an error naming `scenes`.
    pub scene: Option<usize>,
}

impl Default for ImportOptions {
    fn default() -> Self {
        ImportOptions {
            max_bytes: 4 << 30,
            max_keys: 10_000_000,
            max_nodes: 1_000_000,
            max_texels: 64 << 20,
            scene: None,
        }
    }
}

/// Where the data came from: the file label, its folder and the limits.
pub(crate) struct Source<'o> {
    pub file: String,
    pub base_dir: Option<PathBuf>,
    pub options: &'o ImportOptions,
}

impl Source<'_> {
    pub(crate) fn err(&self, element: &str, problem: Problem) -> ImportError {
        ImportError::new(&self.file, element, problem)
    }
}

/// The document being imported, with its loaded buffers.
pub(crate) struct Ctx<'a> {
    pub src: &'a Source<'a>,
    pub doc: &'a gltf::Document,
    pub buffers: Vec<Vec<u8>>,
    /// The decoded bytes of each meshopt-compressed buffer view (`None` for plain views).
    pub decoded_views: Vec<Option<Vec<u8>>>,
    /// The decoded data of the accessors that KHR_draco_mesh_compression primitives name.
    pub draco: draco::DracoAccessors,
    /// KHR_animation_pointer channels, taken out of the JSON before it was parsed.
    pub pointers: Vec<pointer::PointerChannel>,
    pub options: &'a ImportOptions,
    pub warnings: RefCell<Vec<String>>,
}

impl Ctx<'_> {
    pub(crate) fn err(&self, element: &str, problem: Problem) -> ImportError {
        self.src.err(element, problem)
    }

    /// Records a fixed oddity, prefixed with its element.
    /// The scene read: [`ImportOptions::scene`], else the file's `scene`, else scene 0 (`None`
    /// for a file without scenes, or an index past them, which `read_nodes` refuses).
    pub(crate) fn chosen_scene(&self) -> Option<gltf::Scene<'_>> {
        match self.options.scene {
            Some(i) => self.doc.scenes().nth(i),
            None => self.doc.default_scene().or_else(|| self.doc.scenes().next()),
        }
    }

    pub(crate) fn warn(&self, element: &str, message: String) {
        self.warnings.borrow_mut().push(format!("{element}: {message}"));
    }
}

/// Imports a .gltf or .glb file.
///
/// Never panics: a panic below (a bug) is caught and returned as [`Problem::Internal`].
///
/// # Errors
/// An [`ImportError`] naming `path`, the element and the problem.
pub fn import_file(path: &Path, options: &ImportOptions) -> Result<Scene, ImportError> {
    let label = path.display().to_string();
    crate::guard::catch_panic(|| import_file_unguarded(path, &label, options))
        .unwrap_or_else(|message| Err(ImportError::new(&label, "", Problem::Internal(message))))
}

fn import_file_unguarded(path: &Path, label: &str, options: &ImportOptions) -> Result<Scene, ImportError> {
    let label = label.to_string();
    let meta = std::fs::metadata(path).map_err(|e| ImportError::new(&label, "", Problem::io(None, e)))?;
    if meta.is_dir() {
        return Err(ImportError::new(&label, "", Problem::unreadable("is a directory")));
    }
    if meta.len() > options.max_bytes {
        return Err(ImportError::new(
            &label,
            "",
            Problem::TooLarge(format!("{} bytes, over the cap of {}", meta.len(), options.max_bytes)),
        ));
    }
    let bytes = std::fs::read(path).map_err(|e| ImportError::new(&label, "", Problem::io(None, e)))?;
    let base = path.parent().map(Path::to_path_buf);
    let mut scene = import_slice_unguarded(&bytes, &label, base.as_deref(), options)?;
    scene.name = path.file_name().map_or(label, |n| n.to_string_lossy().into_owned());
    Ok(scene)
}

/// Imports glTF or GLB bytes. `label` names the data in errors; external
/// URIs resolve against `base_dir` (none: they are refused).
///
/// Never panics: a panic below (a bug) is caught and returned as [`Problem::Internal`].
///
/// # Errors
/// An [`ImportError`] naming `label`, the element and the problem.
pub fn import_slice(
    bytes: &[u8],
    label: &str,
    base_dir: Option<&Path>,
    options: &ImportOptions,
) -> Result<Scene, ImportError> {
    crate::guard::catch_panic(|| import_slice_unguarded(bytes, label, base_dir, options))
        .unwrap_or_else(|message| Err(ImportError::new(label, "", Problem::Internal(message))))
}

fn import_slice_unguarded(
    bytes: &[u8],
    label: &str,
    base_dir: Option<&Path>,
    options: &ImportOptions,
) -> Result<Scene, ImportError> {
    let src = Source { file: label.to_string(), base_dir: base_dir.map(Path::to_path_buf), options };
    let (json_bytes, bin) = if bytes.starts_with(b"glTF") {
        let parts = buffers::split_glb(&src, bytes)?;
        (parts.json, parts.bin)
    } else {
        let first = bytes.iter().find(|b| !b.is_ascii_whitespace());
        if first != Some(&b'{') && !bytes.starts_with(&[0xEF, 0xBB, 0xBF]) {
            return Err(src.err("", Problem::not_gltf("neither GLB (magic 'glTF') nor JSON")));
        }
        (bytes, None)
    };
    // A UTF-8 byte-order mark is tolerated (editors write one), in .gltf files and GLB chunks.
    let json_bytes = json_bytes.strip_prefix(&[0xEF, 0xBB, 0xBF]).unwrap_or(json_bytes);
    let (root, lenient_integers, pointers) = parse_root(json_bytes)
        .map_err(|e| src.err("", Problem::NotGltf { what: format!("invalid glTF JSON: {e}"), source: Some(e) }))?;
    check_required_extensions(&src, &root)?;
    validate_json(&src, &root)?;
    let doc = gltf::Document::from_json_without_validation(root);
    let compressed = meshopt::compressed_views(&src, &doc)?;
    let skipped = meshopt::fallback_buffers(&src, &doc, &compressed, bin.is_some())?;
    let (buffers, warnings) = buffers::load_buffers(&src, &doc, bin, &skipped)?;
    let decoded_views = meshopt::decode_views(&src, &compressed, &buffers, &skipped)?;
    buffers::check_views(&src, &doc, &buffers, &decoded_views)?;
    let mut warnings = warnings;
    if lenient_integers > 0 {
        warnings.insert(0, "JSON: integers written with a zero fraction (like 1.0) accepted".to_string());
    }
    let mut ctx = Ctx {
        src: &src,
        doc: &doc,
        buffers,
        decoded_views,
        draco: draco::DracoAccessors::new(),
        pointers,
        options,
        warnings: RefCell::new(warnings),
    };
    ctx.draco = draco::decode_all(&ctx)?;
    build_scene(&ctx, label)
}

fn build_scene(ctx: &Ctx, label: &str) -> Res<Scene> {
    let (nodes, roots) = nodes::read_nodes(ctx)?;
    let mut scene = Scene {
        name: label.to_string(),
        nodes,
        roots,
        meshes: mesh::read_meshes(ctx)?,
        skins: nodes::read_skins(ctx)?,
        clips: anim::read_clips(ctx)?,
        materials: material::read_materials(ctx),
        textures: material::read_textures(ctx)?,
        lights: nodes::read_lights(ctx),
        cameras: nodes::read_cameras(ctx),
        extensions_used: ctx.doc.as_json().extensions_used.clone(),
        scene_names: ctx
            .doc
            .scenes()
            .map(|s| s.name().map_or_else(|| format!("scene {}", s.index()), str::to_owned))
            .collect(),
        scene_index: ctx.chosen_scene().map(|s| s.index()),
        ..Default::default()
    };
    nodes::check_attachments(ctx, &scene)?;
    read_analytic(ctx, &mut scene);
    scene.warnings = ctx.warnings.take();
    Ok(scene)
}

/// Parses the glTF JSON. A file that may hold KHR_animation_pointer channels goes through
/// the JSON value, where they are taken out (the `gltf` crate's model cannot hold them).
/// Besides, two things valid JSON readers accept that `gltf`'s strict model does
/// not are patched and parsed again: a scene without `nodes` (the spec makes it optional) and
/// integers written with a zero fraction (`"count": 3.0`, which JSON does not tell apart from
/// `3`). Returns the root, how many numbers were rewritten as integers (non-zero only when
/// that was needed; float fields among them read the same) and the pointer channels taken
/// out; the first error when patching does not help.
fn parse_root(json: &[u8]) -> Result<ParsedRoot, gltf::json::Error> {
    let patchable = |e: &gltf::json::Error| {
        let text = e.to_string();
        text.contains("missing field `nodes`") || text.contains("floating point")
    };
    // Pointer channels (KHR_animation_pointer) have no `target.node`, which the `gltf` crate
    // requires: a file that may hold them goes through the JSON value, where they are taken out.
    let pointers_possible = json.windows(9).any(|w| w == b"\"pointer\"");
    let first = if pointers_possible {
        None
    } else {
        match gltf::json::deserialize::from_slice(json) {
            Ok(root) => return Ok((root, 0, Vec::new())),
            Err(e) if patchable(&e) => Some(e),
            Err(e) => return Err(e),
        }
    };
    let mut value = match serde_json::from_slice::<serde_json::Value>(json) {
        Ok(v) => v,
        Err(e) => return Err(first.unwrap_or(e)),
    };
    let pointers = pointer::take_pointer_channels(&mut value);
    for scene in value.get_mut("scenes").and_then(serde_json::Value::as_array_mut).into_iter().flatten() {
        if let Some(obj) = scene.as_object_mut() {
            obj.entry("nodes").or_insert_with(|| serde_json::json!([]));
        }
    }
    let reparse = |v: &serde_json::Value| serde_json::to_vec(v).and_then(|b| gltf::json::deserialize::from_slice(&b));
    let mut rewritten = 0;
    let mut result = reparse(&value);
    if result.as_ref().is_err_and(|e| e.to_string().contains("floating point")) {
        rewritten = integral_floats_to_integers(&mut value);
        result = reparse(&value);
    }
    match (result, first) {
        (Ok(root), _) => Ok((root, rewritten, pointers)),
        (Err(_), Some(first)) => Err(first),
        (Err(e), None) => Err(e),
    }
}

/// The parsed root, how many numbers were rewritten as integers, and the pointer channels.
type ParsedRoot = (gltf::json::Root, usize, Vec<pointer::PointerChannel>);

/// Rewrites every number written with a zero fraction and a magnitude of at most 2^53 (so the
/// integer is exact) as an integer; returns how many. Float fields read integers as floats,
/// so only integer fields change meaning: from refused to read.
fn integral_floats_to_integers(value: &mut serde_json::Value) -> usize {
    // Iterative: a hostile file can nest arrays deeper than the stack allows recursion.
    let mut stack = vec![value];
    let mut rewritten = 0;
    while let Some(v) = stack.pop() {
        match v {
            serde_json::Value::Number(n) if n.is_f64() => {
                let f = n.as_f64().unwrap_or(f64::NAN);
                if f.fract() == 0.0 && f.abs() <= 9_007_199_254_740_992.0 {
                    *v = serde_json::Value::from(f as i64);
                    rewritten += 1;
                }
            }
            serde_json::Value::Array(a) => stack.extend(a.iter_mut()),
            serde_json::Value::Object(o) => stack.extend(o.values_mut()),
            _ => {}
        }
    }
    rewritten
}

/// Analytic spheres and planes that Kinema's writer stores in the chosen
/// scene's `extras.kinema` (glTF has no such primitives). Bad entries are
/// skipped; material indices out of range fall back to the default.
fn read_analytic(ctx: &Ctx, scene: &mut Scene) {
    let Some(chosen) = ctx.chosen_scene() else { return };
    let Some(raw) = chosen.extras().as_ref() else { return };
    let Ok(value) = serde_json::from_str::<serde_json::Value>(raw.get()) else { return };
    let (mut spheres, mut planes) = crate::export::read_kinema_extras(&value);
    let materials = scene.materials.len();
    let element = format!("scenes[{}].extras.kinema", chosen.index());
    for m in spheres.iter_mut().map(|s| &mut s.material).chain(planes.iter_mut().map(|p| &mut p.material)) {
        if m.is_some_and(|i| i >= materials) {
            ctx.warn(&element, format!("material {m:?} does not exist; default used"));
            *m = None;
        }
    }
    for p in &mut planes {
        p.normal = p.normal.normalize();
    }
    scene.spheres = spheres;
    scene.planes = planes;
}

fn check_required_extensions(src: &Source, root: &gltf::json::Root) -> Res<()> {
    for (i, ext) in root.extensions_required.iter().enumerate() {
        if !SUPPORTED_EXTENSIONS.contains(&ext.as_str()) {
            return Err(src.err(&format!("extensionsRequired[{i}]"), Problem::UnsupportedExtension(ext.clone())));
        }
    }
    Ok(())
}

/// Runs the gltf crate's structural validation and reports the first error.
fn validate_json(src: &Source, root: &gltf::json::Root) -> Res<()> {
    use gltf::json::validation::{Error as VError, Validate};
    precheck::check_root(src, root)?;
    let mut errors: Vec<(String, VError)> = Vec::new();
    root.validate(root, gltf::json::Path::new, &mut |path, error| errors.push((path().to_string(), error)));
    // Unknown optional extensions are fine, and required ones were checked against
    // SUPPORTED_EXTENSIONS already (some of which Kinema reads itself, not the `gltf` crate);
    // everything else is an error.
    let listed = |path: &str| path.starts_with("extensionsUsed") || path.starts_with("extensionsRequired");
    // A texture without `source` was checked by precheck: it has an EXT_texture_webp image.
    // An accessor without `bufferView` is all zeros (glTF 2.0 §3.6.2.2; sparse values, if any,
    // on top), which `Ctx::read_accessor` decodes: gltf-json's "missing" is excused.
    let excused = |path: &str, e: &VError| {
        (matches!(e, VError::Unsupported) && listed(path))
            || (matches!(e, VError::Missing)
                && (precheck::is_webp_only_source(path) || precheck::is_viewless_accessor(path)))
    };
    let first = errors.into_iter().find(|(path, e)| !excused(path, e));
    match first {
        None => Ok(()),
        Some((path, VError::IndexOutOfBounds)) => {
            Err(src.err(&path, Problem::InvalidReference("index out of range".into())))
        }
        Some((path, e)) => Err(src.err(&path, Problem::Schema { source: e })),
    }
}
