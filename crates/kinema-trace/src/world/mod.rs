//! The dynamic world: one BLAS per mesh (shared by the instances of static and rigid meshes,
//! one per deforming instance), spheres in a BLAS of their own, infinite planes tested beside
//! a TLAS over all instances, the posed lights, and copies of the materials and textures.

mod alpha;
mod auto;
mod background;
mod geometry;
mod policy;
mod query;
mod reason;
mod sharing;
mod surface;
mod topology;
mod update;
mod update_auto;

pub use auto::{AutoKeep, AutoRates, AUTO_REPROBE};
pub(crate) use geometry::{MeshGeom, DEFAULT_MATERIAL};
pub use policy::{
    BlasAction, PartialBudget, PolicyParseError, UpdatePolicy, AUTO_FALLBACK, PARTIAL_FRACTION, TSAH_POSES,
};
pub use query::{Target, WorldHit};
pub use reason::Reason;
pub use sharing::BlasSharing;
pub use surface::Surface;
pub use topology::{clip_pose_samples, prepare_policy, TopologyStats};
pub use update::{BlasRecord, TraceCost, UpdateStats};

use crate::lights::Lights;
use crate::TraceError;
use glam::{Affine3A, Mat4};
use kinema_anim::MotionPlan;
use kinema_bvh::{Aabb, Blas, BuildConfig, Instance, Preset, Tlas, TriangleTest};
use kinema_scene::{Material, Plane, Scene, Sphere, Texture};
use policy::PolicyState;
use std::time::Instant;

/// How far from the origin, in metres, traced geometry may reach. Farther instances (their
/// world box at the current pose) and spheres are left out of the TLAS: boxes near `f32::MAX`
/// overflow the BVH's extent and area arithmetic. 1e12 m is far past any real scene.
pub const WORLD_LIMIT: f32 = 1e12;

/// The TLAS is refitted each frame until its SAH cost passes this multiple of its cost right
/// after the last build, then rebuilt (see `kinema bench --crowd` in docs/benchmarks.md).
pub const TLAS_REFIT_LIMIT: f32 = 1.2;

/// True when `b` is empty or lies within [`WORLD_LIMIT`] of the origin (false for NaN).
fn within_limit(b: &Aabb) -> bool {
    let l = glam::Vec3::splat(WORLD_LIMIT);
    b.is_empty() || (b.min.cmpge(-l).all() && b.max.cmple(l).all())
}

/// True when `sphere` is finite, has a positive radius, and lies within [`WORLD_LIMIT`].
fn sphere_in_limit(s: &Sphere) -> bool {
    let r = glam::Vec3::splat(s.radius);
    s.center.is_finite() && s.radius > 0.0 && within_limit(&Aabb::new(s.center - r, s.center + r))
}

/// How a [`World`] builds and traces its BVHs.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct WorldConfig {
    /// Builder settings for every BLAS (the TLAS uses its own).
    pub build: BuildConfig,
    /// Ray/triangle test for every query.
    pub triangle_test: TriangleTest,
    /// Add a directional light when the scene has no lights.
    pub default_light: bool,
    /// Let `auto` make its rebuilds of 0.5 ms or more on a background thread (true); false
    /// makes every rebuild in the frame, as a test of the cost model wants.
    pub background_rebuilds: bool,
}

impl Default for WorldConfig {
    fn default() -> Self {
        WorldConfig {
            build: BuildConfig::balanced(),
            triangle_test: TriangleTest::Watertight,
            default_light: true,
            background_rebuilds: true,
        }
    }
}

impl WorldConfig {
    /// The default configuration with a named builder preset.
    #[must_use]
    pub fn with_preset(preset: Preset) -> Self {
        WorldConfig { build: BuildConfig::preset(preset), ..Default::default() }
    }
}

/// What a BLAS holds.
#[derive(Clone, Debug)]
pub(crate) enum BlasKind {
    /// Triangles of a mesh, shaded from `geoms[b]` for BLAS `b`; `deform` is the motion-plan
    /// instance whose deformed vertices it follows (None: static or rigid, shared).
    /// `animated` is false for geometry posed once at load (static skin or morph weights).
    /// `group` is the crowd group whose deformation it follows (0 without a crowd).
    Mesh { deform: Option<usize>, animated: bool, group: usize },
    /// All of the scene's analytic spheres.
    Spheres,
}

/// Bookkeeping for one BLAS.
#[derive(Clone, Debug)]
pub(crate) struct BlasMeta {
    pub name: std::sync::Arc<str>,
    pub kind: BlasKind,
    pub policy: PolicyState,
    /// `auto`'s measurements and clip tree (kept across rebuilds).
    pub auto: auto::AutoState,
}

/// One TLAS instance and what shades it.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Slot {
    /// The placing node (None for the sphere instance).
    pub node: Option<usize>,
    /// Geometry index (None for the sphere instance).
    pub geom: Option<usize>,
    /// Vertices are already in world space (skinned): the transform is the placement alone.
    pub world_space: bool,
    /// The crowd member it belongs to (an index into `World::placements`), None for content
    /// that is there once.
    pub member: Option<u32>,
    /// The crowd group whose pose places it (0 without a crowd).
    pub group: u32,
    /// Its EXT_mesh_gpu_instancing transform (an index into `World::locals`), applied under
    /// the node's; None for a node's mesh drawn once.
    pub local: Option<u32>,
}

/// The traced scene at one moment: BLASes, TLAS, planes, posed lights, materials, textures.
///
/// Made once per scene and motion plan with [`World::new`]; each frame
/// [`World::update`] moves it to a new pose. Queries ([`World::intersect`],
/// [`World::occluded`]) take `&self` and may run on many threads at once.
#[derive(Clone, Debug)]
pub struct World {
    /// Mesh BLAS `b` shades from `geoms[b]` (every mesh BLAS pushes its geometry with it);
    /// the spheres' BLAS, if any, is last and has no geometry.
    pub(crate) blases: Vec<Blas>,
    pub(crate) meta: Vec<BlasMeta>,
    pub(crate) geoms: Vec<MeshGeom>,
    pub(crate) slots: Vec<Slot>,
    /// world_from_copy per crowd member (empty without a crowd).
    pub(crate) placements: Vec<Affine3A>,
    /// node_from_instance of every EXT_mesh_gpu_instancing instance, for `Slot::local`.
    pub(crate) locals: Vec<Affine3A>,
    pub(crate) instances: Vec<Instance>,
    pub(crate) tlas: Tlas,
    pub(crate) spheres: Vec<Sphere>,
    pub(crate) planes: Vec<Plane>,
    pub(crate) materials: Vec<Material>,
    pub(crate) textures: Vec<Texture>,
    pub(crate) default_material: Material,
    pub(crate) lights: Lights,
    pub(crate) config: WorldConfig,
    /// True once an update was given a trace time (the `Auto` policy's cost model is usable).
    pub(crate) calibrated: bool,
    pub(crate) bounds: Aabb,
    /// Some material is `MASK` or `BLEND`: queries test coverage at each hit.
    pub(crate) alpha_tested: bool,
    /// Per material: its emissive factor or strength is animated (its triangles stay light
    /// candidates while they are dark).
    pub(crate) animated_emission: Vec<bool>,
    /// Scratch of the `Auto` cost model (per-BLAS weights), kept so an update allocates less.
    pub(crate) lost_weight: Vec<f64>,
    /// Every BLAS's box (`blases[b].bounds()`), current after each BLAS update and TLAS
    /// rebuild; placing instances and refitting the TLAS read it instead of each BLAS's root.
    pub(crate) blas_boxes: Vec<Aabb>,
    /// `async`: the background rebuild of each mesh BLAS in flight.
    pub(crate) background: background::Background,
    /// What [`crate::Environment::Map`] shows (shared: a world clone keeps the same map).
    pub(crate) env_map: Option<std::sync::Arc<crate::envmap::EnvMap>>,
}

fn affine(m: &Mat4) -> Affine3A {
    Affine3A::from_mat4(*m)
}

impl World {
    /// Builds the world of `scene` at its rest pose, for the instances of `plan` (which must
    /// have been made from this scene). Deforming instances get their own BLAS over the rest
    /// positions; the first [`World::update`] rebuilds them over the posed vertices.
    ///
    /// # Errors
    /// [`TraceError::PlanMismatch`] when `plan` does not fit `scene`; [`TraceError::Bvh`] when
    /// a mesh cannot be built (non-finite data, too many triangles). Never panics: a panic
    /// below (a bug) is caught and returned as [`TraceError::Internal`].
    pub fn new(scene: &Scene, plan: &MotionPlan, config: &WorldConfig) -> Result<World, TraceError> {
        kinema_scene::guard::catch_panic(|| Self::new_unguarded(scene, plan, config))
            .unwrap_or_else(|m| Err(TraceError::Internal(m)))
    }

    fn new_unguarded(scene: &Scene, plan: &MotionPlan, config: &WorldConfig) -> Result<World, TraceError> {
        check_plan(scene, plan)?;
        let mut w = World {
            blases: Vec::new(),
            meta: Vec::new(),
            geoms: Vec::new(),
            slots: Vec::new(),
            placements: Vec::new(),
            locals: Vec::new(),
            instances: Vec::new(),
            tlas: Tlas::default(),
            spheres: scene.spheres.iter().filter(|s| sphere_in_limit(s)).copied().collect(),
            planes: scene.planes.iter().filter_map(Plane::normalized).collect(),
            materials: scene.materials.clone(),
            textures: scene.textures.clone(),
            default_material: Material::default(),
            lights: Lights::new(scene, config.default_light),
            config: *config,
            calibrated: false,
            bounds: Aabb::EMPTY,
            alpha_tested: scene.materials.iter().any(alpha::needs_alpha_test),
            animated_emission: animated_emission(scene),
            lost_weight: Vec::new(),
            blas_boxes: Vec::new(),
            background: background::Background::default(),
            env_map: None,
        };
        let rest = scene.rest_world_matrices();
        let visible = scene.visible_nodes();
        let crowd = plan.crowd.as_ref();
        w.placements = crowd.map_or_else(Vec::new, |c| c.members.iter().map(|m| affine(&m.placement)).collect());
        if let Some(c) = crowd {
            if w.planes.is_empty() {
                w.planes.push(Plane { normal: glam::Vec3::Y, offset: c.floor_y, material: None });
            }
        }
        let mut shared: Vec<Option<(usize, usize)>> = vec![None; scene.meshes.len()];
        for (i, inst) in plan.instances.iter().enumerate() {
            let copies: Vec<(Option<u32>, usize)> = match crowd.filter(|c| c.copied.get(i) == Some(&true)) {
                Some(c) => c.members.iter().enumerate().map(|(m, cm)| (Some(m as u32), cm.group)).collect(),
                None => vec![(None, 0)],
            };
            let deforming = inst.motion.is_deforming();
            // Posed geometry of its own: one BLAS per group that poses it differently.
            let mut own: std::collections::HashMap<usize, (usize, usize)> = std::collections::HashMap::new();
            for (member, group) in copies {
                let (blas, geom) = if inst.has_posed_geometry() {
                    let key = if deforming { group } else { 0 };
                    match own.get(&key) {
                        Some(&bg) => bg,
                        None => {
                            let bg = w.add_mesh_blas(scene, inst.mesh, Some((i, deforming, key)), crowd.is_some())?;
                            own.insert(key, bg);
                            bg
                        }
                    }
                } else if let Some(bg) = shared[inst.mesh] {
                    bg
                } else {
                    let bg = w.add_mesh_blas(scene, inst.mesh, None, false)?;
                    shared[inst.mesh] = Some(bg);
                    bg
                };
                let placed = if inst.skinned { Affine3A::IDENTITY } else { affine(&rest[inst.node]) };
                let placement = member.map_or(Affine3A::IDENTITY, |m| w.placements[m as usize]);
                // EXT_mesh_gpu_instancing: one TLAS instance per transform, all on this BLAS.
                let gpu = if inst.skinned { &[][..] } else { &scene.nodes[inst.node].gpu_instances[..] };
                let locals: Vec<Option<u32>> = if gpu.is_empty() {
                    vec![None]
                } else {
                    let first = w.locals.len() as u32;
                    w.locals.extend(gpu.iter().map(affine));
                    (first..w.locals.len() as u32).map(Some).collect()
                };
                for local in locals {
                    let (node, geom, world_space, group) = (Some(inst.node), Some(geom), inst.skinned, group as u32);
                    w.slots.push(Slot { node, geom, world_space, member, group, local });
                    let l = local.map_or(Affine3A::IDENTITY, |k| w.locals[k as usize]);
                    // A node KHR_node_visibility hides gets a zero transform, which the TLAS skips.
                    let shown = if visible[inst.node] { Affine3A::IDENTITY } else { Affine3A::ZERO };
                    w.instances.push(Instance::new(blas as u32, shown * placement * placed * l));
                }
            }
        }
        w.add_spheres()?;
        w.rebuild_tlas();
        w.pose_lights(&rest, &visible);
        Ok(w)
    }

    /// Adds a BLAS over `mesh`'s rest positions and returns `(blas, geometry)` indices;
    /// `deform` is `(plan instance, animated, crowd group)` for an instance with posed geometry
    /// of its own; `crowd` adds the group to the name.
    fn add_mesh_blas(
        &mut self,
        scene: &Scene,
        mesh: usize,
        deform: Option<(usize, bool, usize)>,
        crowd: bool,
    ) -> Result<(usize, usize), TraceError> {
        let m = &scene.meshes[mesh];
        let mut geom = MeshGeom::from_mesh(m, scene.materials.len());
        if deform.is_some() {
            geom.tangents.clear();
        }
        let name = m.name.clone().unwrap_or_else(|| format!("mesh {mesh}"));
        let start = Instant::now();
        let blas = Blas::build(&geom.positions, &geom.indices, &self.config.build)
            .map_err(|source| TraceError::Bvh { what: name.clone(), source })?;
        let policy = PolicyState {
            sah: blas.sah_cost(),
            sah_at_rebuild: blas.sah_cost(),
            rebuild_ms: kinema_anim::ms_since(start),
            fresh: deform.is_some(),
            ..Default::default()
        };
        let name = match deform {
            Some((i, _, g)) if crowd => format!("{name} #{i} g{g}"),
            Some((i, _, _)) => format!("{name} #{i}"),
            None => name,
        };
        self.geoms.push(geom);
        let kind = BlasKind::Mesh {
            deform: deform.map(|d| d.0),
            animated: deform.is_some_and(|d| d.1),
            group: deform.map_or(0, |d| d.2),
        };
        self.meta.push(BlasMeta { name: name.into(), kind, policy, auto: auto::AutoState::default() });
        self.blases.push(blas);
        Ok((self.blases.len() - 1, self.geoms.len() - 1))
    }

    fn add_spheres(&mut self) -> Result<(), TraceError> {
        if self.spheres.is_empty() {
            return Ok(());
        }
        let s: Vec<_> = self.spheres.iter().map(|s| (s.center, s.radius)).collect();
        let blas = Blas::build_spheres(&s, &self.config.build)
            .map_err(|source| TraceError::Bvh { what: "the spheres".into(), source })?;
        let sah = blas.sah_cost();
        let policy = PolicyState { sah, sah_at_rebuild: sah, ..Default::default() };
        self.meta.push(BlasMeta {
            name: "spheres".into(),
            kind: BlasKind::Spheres,
            policy,
            auto: auto::AutoState::default(),
        });
        self.blases.push(blas);
        self.slots.push(Slot { node: None, geom: None, world_space: true, member: None, group: 0, local: None });
        self.instances.push(Instance::new(self.blases.len() as u32 - 1, Affine3A::IDENTITY));
        Ok(())
    }

    /// Places the lights (and emissive triangles) by the node matrices `world_from_node`,
    /// leaving out lights on nodes `visible` hides.
    pub(crate) fn pose_lights(&mut self, world_from_node: &[Mat4], visible: &[bool]) {
        let mut lights = std::mem::take(&mut self.lights);
        lights.pose(world_from_node, visible, self);
        self.lights = lights;
    }

    /// Rebuilds the TLAS over the current instances and refreshes the world bounds.
    pub(crate) fn rebuild_tlas(&mut self) {
        self.blas_boxes.clear();
        self.blas_boxes.extend(self.blases.iter().map(Blas::bounds));
        self.limit_instances();
        self.tlas.rebuild(&self.instances, &self.blas_boxes, Tlas::DEFAULT_BUILDER);
        self.bounds = self.tlas.bounds();
    }

    /// Moves the TLAS to the current instances: a refit while that is possible and its SAH
    /// cost stays within [`TLAS_REFIT_LIMIT`] of the last build's, else a rebuild. Returns
    /// whether it rebuilt and the SAH cost over the built cost (1 after a rebuild; 0 for an
    /// empty TLAS). The hits are the same either way (ties resolve by index).
    pub(crate) fn update_tlas(&mut self) -> (bool, f32) {
        self.limit_instances();
        let ratio = |t: &Tlas| t.sah_cost() / t.built_sah_cost().max(f32::MIN_POSITIVE);
        let refitted = self.tlas.refit_with_boxes(&self.instances, &self.blas_boxes).then(|| ratio(&self.tlas));
        let result = match refitted.filter(|&r| r <= TLAS_REFIT_LIMIT) {
            Some(r) => (false, r),
            None => {
                self.tlas.rebuild(&self.instances, &self.blas_boxes, Tlas::DEFAULT_BUILDER);
                (true, ratio(&self.tlas))
            }
        };
        self.bounds = self.tlas.bounds();
        result
    }

    /// Instances reaching past [`WORLD_LIMIT`] get a zero transform, which the TLAS skips (the
    /// next update places them anew).
    fn limit_instances(&mut self) {
        for inst in &mut self.instances {
            let Some(&b) = self.blas_boxes.get(inst.blas as usize) else { continue };
            let m = inst.world_from_object;
            let placed = b.corners().iter().fold(Aabb::EMPTY, |a, &c| a.grow(m.transform_point3(c)));
            if !b.is_empty() && !within_limit(&placed) {
                *inst = Instance::new(inst.blas, Affine3A::ZERO);
            }
        }
    }

    /// The configuration the world was made with.
    #[must_use]
    pub fn config(&self) -> &WorldConfig {
        &self.config
    }

    /// Sets the map [`crate::Environment::Map`] shows (`None`: it shows the default sky).
    pub fn set_environment_map(&mut self, map: Option<std::sync::Arc<crate::envmap::EnvMap>>) {
        self.env_map = map;
    }

    /// The environment map, if one is set.
    #[must_use]
    pub fn environment_map(&self) -> Option<&crate::envmap::EnvMap> {
        self.env_map.as_deref()
    }

    /// World-space box of everything but the planes (empty for a scene of planes only).
    #[must_use]
    pub fn bounds(&self) -> Aabb {
        self.bounds
    }

    /// Number of BLASes (meshes shared by static/rigid instances count once).
    #[must_use]
    pub fn blas_count(&self) -> usize {
        self.blases.len()
    }

    /// Number of TLAS instances (mesh instances, plus one for the spheres if any).
    #[must_use]
    pub fn instance_count(&self) -> usize {
        self.instances.len()
    }

    /// Triangles over all BLASes (a shared mesh counted once).
    #[must_use]
    pub fn triangle_count(&self) -> usize {
        self.geoms.iter().map(MeshGeom::triangle_count).sum()
    }

    /// The BLASes, in the order of [`UpdateStats::blas`].
    #[must_use]
    pub fn blases(&self) -> &[Blas] {
        &self.blases
    }

    /// The TLAS instances (`Hit::inst` indexes this).
    #[must_use]
    pub fn instances(&self) -> &[Instance] {
        &self.instances
    }

    /// The TLAS.
    #[must_use]
    pub fn tlas(&self) -> &Tlas {
        &self.tlas
    }

    /// The posed punctual lights (including the default sun when the scene has no lights).
    #[must_use]
    pub fn lights(&self) -> &[crate::PunctualLight] {
        &self.lights.punctual
    }

    /// `(instance, triangle)` of every triangle whose material emits light, or whose emission
    /// is animated.
    pub(crate) fn emissive_triangles(&self) -> Vec<(u32, u32)> {
        let mut out = Vec::new();
        for (i, slot) in self.slots.iter().enumerate() {
            let Some(g) = slot.geom.and_then(|g| self.geoms.get(g)) else { continue };
            for (t, &m) in g.tri_material.iter().enumerate() {
                let mat = self.material(m);
                let animated = self.animated_emission.get(m as usize) == Some(&true);
                if animated || (mat.emissive * mat.emissive_strength).max_element() > 0.0 {
                    out.push((i as u32, t as u32));
                }
            }
        }
        out
    }

    /// The world-space vertices of triangle `prim` of instance `inst` (zeros, a triangle of
    /// no area, when either is out of range).
    pub(crate) fn world_triangle(&self, inst: usize, prim: usize) -> [glam::Vec3; 3] {
        let (Some(v), Some(i)) = (self.object_triangle(inst, prim), self.instances.get(inst)) else {
            return [glam::Vec3::ZERO; 3];
        };
        v.map(|v| i.world_from_object.transform_point3(v))
    }

    /// The object-space vertices of triangle `prim` of instance `inst` as it is posed now: from
    /// the mesh's geometry, or from its BLAS where the geometry does not follow the pose
    /// ([`MeshGeom::posed_in_blas`]); the same bits either way. `None` out of range.
    pub(crate) fn object_triangle(&self, inst: usize, prim: usize) -> Option<[glam::Vec3; 3]> {
        let g = self.geoms.get(self.slots.get(inst)?.geom?)?;
        if g.posed_in_blas {
            self.blases.get(self.instances.get(inst)?.blas as usize)?.triangle(prim)
        } else {
            g.triangle(prim)
        }
    }

    /// The material of index `m` (or the default one for [`DEFAULT_MATERIAL`] / out of range).
    #[inline]
    pub(crate) fn material(&self, m: u32) -> &Material {
        self.materials.get(m as usize).unwrap_or(&self.default_material)
    }
}

/// Per material of `scene`: a clip animates its emissive factor or strength.
fn animated_emission(scene: &Scene) -> Vec<bool> {
    let mut out = vec![false; scene.materials.len()];
    for t in kinema_anim::animated_properties(scene) {
        if let kinema_scene::AnimatedProperty::Material { material, field } = t {
            use kinema_scene::MaterialField::{Emissive, EmissiveStrength};
            if matches!(field, Emissive | EmissiveStrength) && material < out.len() {
                out[material] = true;
            }
        }
    }
    out
}

fn check_plan(scene: &Scene, plan: &MotionPlan) -> Result<(), TraceError> {
    let insts = scene.mesh_instances();
    if insts.len() != plan.instances.len() {
        return Err(TraceError::PlanMismatch(format!(
            "{} mesh instances in the scene, {} in the plan",
            insts.len(),
            plan.instances.len()
        )));
    }
    for (a, b) in insts.iter().zip(&plan.instances) {
        if a.node != b.node || a.mesh != b.mesh || b.mesh >= scene.meshes.len() {
            return Err(TraceError::PlanMismatch(format!("instance of node {} differs", b.node)));
        }
    }
    Ok(())
}
