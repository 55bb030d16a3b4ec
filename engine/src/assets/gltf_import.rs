//! glTF 2.0 import (the `gltf` crate): meshes (indexed or not, any index type, sparse
//! accessors, strips and fans converted to lists), the node hierarchy (TRS or matrix),
//! metallic-roughness materials with KHR_materials_transmission / _ior / _emissive_strength,
//! base-colour and normal textures with their samplers, vertex colours. Skins, morph targets
//! and animations are not evaluated: the rest pose is loaded and one warning is logged.
//!
//! Every accessor is bounds-checked against its buffer view before it is read, so a
//! malformed file gives an error naming the accessor instead of a panic.

use super::gltf_check::{self, Findings};
use super::texture::{Filter, Wrap};
use super::{Assets, MeshData, SamplerDesc, TextureData, Vertex};
use crate::components::{Light, LightKind, Material, MeshHandle, Mobility, Name, Parent, TextureHandle, Transform};
use crate::error::{EngineError, Result};
use glam::{Mat4, Vec3};
use gltf::mesh::Mode;
use std::collections::HashMap;
use std::path::{Path, PathBuf};

/// One node of the imported hierarchy. `primitives` are drawn with the node's transform.
#[derive(Clone, Debug)]
pub struct GltfNode {
    pub name: String,
    pub local: Transform,
    pub parent: Option<usize>,
    pub primitives: Vec<(MeshHandle, Material)>,
    /// KHR_lights_punctual light attached to the node.
    pub light: Option<Light>,
}

/// What a glTF file contains, for `game inspect` and tests.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct GltfStats {
    pub nodes: usize,
    pub meshes: usize,
    pub primitives: usize,
    pub triangles: usize,
    pub materials: usize,
    pub textures: usize,
    pub images: usize,
    pub skins: usize,
    pub animations: usize,
    pub cameras: usize,
    pub lights: usize,
}

#[derive(Clone, Debug)]
pub struct GltfScene {
    pub path: PathBuf,
    pub nodes: Vec<GltfNode>,
    pub stats: GltfStats,
}

impl GltfScene {
    /// Bounds of all primitives, in the file's root space.
    pub fn bounds(&self, assets: &Assets) -> super::Aabb {
        let mut world = vec![Mat4::IDENTITY; self.nodes.len()];
        let mut out = super::Aabb::EMPTY;
        for (i, node) in self.nodes.iter().enumerate() {
            // Parents precede children in `nodes` (depth-first order).
            let parent = node.parent.map(|p| world[p]).unwrap_or(Mat4::IDENTITY);
            world[i] = parent * node.local.matrix();
            for (mesh, _) in &node.primitives {
                out = out.union(&assets.mesh(*mesh).bounds.transformed(&world[i]));
            }
        }
        out
    }
}

fn err(path: &Path, message: impl Into<String>) -> EngineError {
    EngineError::Gltf {
        path: path.to_path_buf(),
        message: message.into(),
    }
}

/// Loads a `.gltf` or `.glb` file, adding its meshes and textures to `assets`.
pub fn load_gltf(path: &Path, assets: &mut Assets) -> Result<GltfScene> {
    let bytes = super::read_asset_file(path)?;
    load_gltf_from_slice(path, &bytes, assets)
}

/// As [`load_gltf`], from bytes already in memory; `path` names the file in errors and
/// is the base for relative URIs. Warnings are logged; any error fails the load, and
/// the message lists every error in the file.
pub fn load_gltf_from_slice(path: &Path, bytes: &[u8], assets: &mut Assets) -> Result<GltfScene> {
    let GltfImport { scene, findings } = import_gltf(path, bytes, assets);
    for warning in findings.warnings() {
        log::warn!("{}: {warning}", path.display());
    }
    let errors: Vec<String> = findings.errors().map(ToString::to_string).collect();
    match (scene, errors.len()) {
        (Some(scene), 0) => Ok(scene),
        (_, 1) => Err(err(path, errors[0].clone())),
        (_, n) => Err(err(path, format!("{n} errors:\n  {}", errors.join("\n  ")))),
    }
}

/// What [`import_gltf`] found: the scene, unless there were errors, and every finding.
pub struct GltfImport {
    pub scene: Option<GltfScene>,
    pub findings: Findings,
}

/// Checks the whole file ([`super::gltf_check`]) and imports it when no error was found.
/// Never fails: every problem is a finding.
pub fn import_gltf(path: &Path, bytes: &[u8], assets: &mut Assets) -> GltfImport {
    let mut findings = Findings::default();
    let scene = import_checked(path, bytes, assets, &mut findings);
    GltfImport {
        scene: scene.filter(|_| !findings.has_errors()),
        findings,
    }
}

fn import_checked(path: &Path, bytes: &[u8], assets: &mut Assets, findings: &mut Findings) -> Option<GltfScene> {
    let base = path.parent().unwrap_or(Path::new("."));
    gltf_check::check_glb_header(bytes, findings);
    if findings.has_errors() {
        return None;
    }
    let gltf::Gltf { document, blob } = match gltf::Gltf::from_slice_without_validation(bytes) {
        Ok(g) => g,
        Err(e) => {
            gltf_check::parse_failure(&e.to_string(), findings);
            return None;
        }
    };
    let json = document.into_json();
    let references_sound = gltf_check::check_json(&json, findings);
    let buffers = gltf_check::load_buffers(&json, base, blob, findings);
    if !references_sound {
        return None;
    }
    if json.scene.is_none() && json.scenes.is_empty() && !json.nodes.is_empty() {
        findings.add(
            "NO_SCENE",
            "",
            "the file has no `scene` or `scenes`: every root node is imported",
        );
    }
    let document = gltf::Document::from_json_without_validation(json);
    check_accessors(&document, &buffers, findings);
    check_attribute_types(&document, findings);
    check_shared_views_without_stride(&document, findings);
    check_texture_coordinates(&document, findings);
    if findings.has_errors() {
        return None;
    }
    let buffers: Vec<gltf::buffer::Data> = buffers
        .into_iter()
        .map(|b| gltf::buffer::Data(b.unwrap_or_default()))
        .collect();

    let mut importer = Importer {
        path,
        base,
        buffers: &buffers,
        assets,
        textures: HashMap::new(),
        stats: GltfStats::default(),
        findings,
    };
    importer.stats.meshes = document.meshes().count();
    importer.stats.materials = document.materials().count();
    importer.stats.textures = document.textures().count();
    importer.stats.images = document.images().count();
    importer.stats.skins = document.skins().count();
    importer.stats.animations = document.animations().count();
    importer.stats.cameras = document.cameras().count();
    importer.stats.lights = document.lights().map(|l| l.count()).unwrap_or(0);
    if importer.stats.skins > 0 {
        importer.findings.add(
            "UNSUPPORTED_FEATURE",
            "/skins",
            "skins are not evaluated: the rest pose is drawn",
        );
    }
    if importer.stats.animations > 0 {
        importer.findings.add(
            "UNSUPPORTED_FEATURE",
            "/animations",
            "animations are not played: the rest pose is drawn",
        );
    }

    // Meshes first (each glTF mesh may be instanced by several nodes).
    let meshes: Vec<Vec<(MeshHandle, Material)>> = document.meshes().map(|mesh| importer.mesh(&mesh)).collect();
    let stats = importer.stats;
    if findings.has_errors() {
        return None;
    }

    // Hierarchy: the default scene, else the first, else every root node. The node
    // graph is a forest (checked above), so the walk reaches each node once.
    let roots: Vec<gltf::Node> = match document.default_scene().or_else(|| document.scenes().next()) {
        Some(scene) => scene.nodes().collect(),
        None => {
            let mut is_child = vec![false; document.nodes().count()];
            for n in document.nodes() {
                for c in n.children() {
                    is_child[c.index()] = true;
                }
            }
            document.nodes().filter(|n| !is_child[n.index()]).collect()
        }
    };
    let mut nodes = Vec::new();
    let mut stack: Vec<(gltf::Node, Option<usize>)> = roots.into_iter().rev().map(|n| (n, None)).collect();
    while let Some((node, parent)) = stack.pop() {
        let local = match node.transform() {
            gltf::scene::Transform::Matrix { matrix } => Transform::from_matrix(Mat4::from_cols_array_2d(&matrix)),
            gltf::scene::Transform::Decomposed {
                translation,
                rotation,
                scale,
            } => Transform {
                translation: translation.into(),
                rotation: glam::Quat::from_array(rotation).normalize(),
                scale: scale.into(),
            },
        };
        let primitives = node.mesh().map(|m| meshes[m.index()].clone()).unwrap_or_default();
        let light = node.light().map(|l| punctual_light(&l));
        let index = nodes.len();
        nodes.push(GltfNode {
            light,
            name: node
                .name()
                .map(str::to_owned)
                .unwrap_or_else(|| format!("node{}", node.index())),
            local,
            parent,
            primitives,
        });
        for child in node.children().collect::<Vec<_>>().into_iter().rev() {
            stack.push((child, Some(index)));
        }
    }
    let mut stats = stats;
    stats.nodes = nodes.len();
    Some(GltfScene {
        path: path.to_path_buf(),
        nodes,
        stats,
    })
}

/// KHR_lights_punctual → engine light. A light without a range reaches "infinitely"
/// far in glTF; the engine's smooth window needs a finite one, so it gets the distance
/// at which inverse-square falloff has dropped the intensity below 1/1000 of a unit.
fn punctual_light(l: &gltf::khr_lights_punctual::Light) -> Light {
    use gltf::khr_lights_punctual::Kind;
    let range = l.range().unwrap_or_else(|| (l.intensity().max(1e-3) * 1000.0).sqrt());
    let kind = match l.kind() {
        Kind::Directional => LightKind::Directional,
        Kind::Point => LightKind::Point { range },
        Kind::Spot {
            inner_cone_angle,
            outer_cone_angle,
        } => LightKind::Spot {
            range,
            inner_deg: inner_cone_angle.to_degrees(),
            outer_deg: outer_cone_angle.to_degrees(),
        },
    };
    Light {
        kind,
        color: l.color(),
        intensity: l.intensity(),
        softness: 1.0,
        lc_shadows: true,
    }
}

/// Every accessor (and sparse sub-accessor) lies inside its buffer view, with a stride
/// no smaller than its element, so the readers below cannot go out of bounds. Views
/// whose buffer could not be read are skipped: that buffer already has its finding.
fn check_accessors(document: &gltf::Document, buffers: &[Option<Vec<u8>>], findings: &mut Findings) {
    let loaded = |view: &gltf::buffer::View| buffers.get(view.buffer().index()).is_some_and(Option::is_some);
    let fits = |view: &gltf::buffer::View, offset: usize, count: usize, elem: usize, stride: usize| {
        let needed = if count == 0 {
            Some(0)
        } else {
            (count - 1)
                .checked_mul(stride)
                .and_then(|n| n.checked_add(elem))
                .and_then(|n| n.checked_add(offset))
        };
        needed.is_some_and(|n| n <= view.length())
    };
    for acc in document.accessors() {
        let at = format!("/accessors/{}", acc.index());
        let elem = acc.size();
        if let Some(view) = acc.view().filter(loaded) {
            let stride = view.stride().unwrap_or(elem);
            if stride < elem && acc.count() > 1 {
                findings.add(
                    "ACCESSOR_SMALL_BYTESTRIDE",
                    &at,
                    format!(
                        "buffer view {} has byteStride {stride}, less than the element's {elem} bytes",
                        view.index()
                    ),
                );
            } else if !fits(&view, acc.offset(), acc.count(), elem, stride) {
                findings.add(
                    "ACCESSOR_TOO_LONG",
                    &at,
                    format!(
                        "{} elements of {elem} bytes (stride {stride}, offset {}) do not fit buffer view {} of {} bytes",
                        acc.count(),
                        acc.offset(),
                        view.index(),
                        view.length()
                    ),
                );
            }
        }
        let Some(sparse) = acc.sparse() else { continue };
        let (idx, vals) = (sparse.indices(), sparse.values());
        let idx_size = match idx.index_type() {
            gltf::accessor::sparse::IndexType::U8 => 1,
            gltf::accessor::sparse::IndexType::U16 => 2,
            gltf::accessor::sparse::IndexType::U32 => 4,
        };
        if !loaded(&idx.view()) || !loaded(&vals.view()) {
            continue;
        }
        let mut sound = true;
        for (what, view, offset, elem) in [
            ("indices", idx.view(), idx.offset(), idx_size),
            ("values", vals.view(), vals.offset(), elem),
        ] {
            if !fits(&view, offset, sparse.count(), elem, elem) {
                sound = false;
                findings.add(
                    "ACCESSOR_TOO_LONG",
                    format!("{at}/sparse/{what}"),
                    format!(
                        "{} sparse {what} do not fit buffer view {} of {} bytes",
                        sparse.count(),
                        view.index(),
                        view.length()
                    ),
                );
            }
        }
        let data = buffers[idx.view().buffer().index()].as_deref().unwrap_or_default();
        let start = idx.view().offset() + idx.offset();
        let in_buffer = start
            .checked_add(sparse.count() * idx_size)
            .is_some_and(|end| end <= data.len());
        if !sound || !in_buffer {
            continue;
        }
        // Sparse indices must address elements of the accessor.
        for k in 0..sparse.count() {
            let at_byte = start + k * idx_size;
            let i = match idx_size {
                1 => data[at_byte] as usize,
                2 => u16::from_le_bytes([data[at_byte], data[at_byte + 1]]) as usize,
                _ => u32::from_le_bytes([data[at_byte], data[at_byte + 1], data[at_byte + 2], data[at_byte + 3]])
                    as usize,
            };
            if i >= acc.count() {
                findings.add(
                    "ACCESSOR_SPARSE_INDEX_OOB",
                    format!("{at}/sparse/indices"),
                    format!("sparse index {i} at {k} is out of range (count {})", acc.count()),
                );
                break;
            }
        }
    }
}

/// The accessor type and component type of every attribute the importer reads, and of
/// the indices, as the glTF spec's attribute table allows (the `gltf` crate's readers
/// assume them: a VEC2 POSITION would be read as VEC3 past its data). Found by fuzzing.
fn check_attribute_types(document: &gltf::Document, findings: &mut Findings) {
    use gltf::accessor::{DataType as C, Dimensions as D};
    use gltf::Semantic;
    for mesh in document.meshes() {
        for prim in mesh.primitives() {
            let at = format!("/meshes/{}/primitives/{}", mesh.index(), prim.index());
            for (semantic, acc) in prim.attributes() {
                let (dims, comp, normalized) = (acc.dimensions(), acc.data_type(), acc.normalized());
                let float_or_unorm = comp == C::F32 || (normalized && matches!(comp, C::U8 | C::U16));
                let ok = match &semantic {
                    Semantic::Positions | Semantic::Normals => dims == D::Vec3 && comp == C::F32,
                    Semantic::Tangents => dims == D::Vec4 && comp == C::F32,
                    Semantic::TexCoords(_) => dims == D::Vec2 && float_or_unorm,
                    Semantic::Colors(_) => matches!(dims, D::Vec3 | D::Vec4) && float_or_unorm,
                    _ => true, // joints, weights, extras: not read
                };
                if !ok {
                    findings.add(
                        "MESH_PRIMITIVE_ATTRIBUTES_ACCESSOR_INVALID_FORMAT",
                        format!("{at}/attributes/{}", semantic.to_string()),
                        format!(
                            "accessor {} is {dims:?} of {comp:?}{}, which the glTF spec does not allow for it",
                            acc.index(),
                            if normalized { " (normalized)" } else { "" }
                        ),
                    );
                }
            }
            if let Some(acc) = prim.indices() {
                if acc.dimensions() != D::Scalar || !matches!(acc.data_type(), C::U8 | C::U16 | C::U32) {
                    findings.add(
                        "MESH_PRIMITIVE_INDICES_ACCESSOR_INVALID_FORMAT",
                        format!("{at}/indices"),
                        format!(
                            "accessor {} is {:?} of {:?}; indices are unsigned scalars",
                            acc.index(),
                            acc.dimensions(),
                            acc.data_type()
                        ),
                    );
                }
            }
        }
    }
}

/// Each texture a primitive's material samples names a TEXCOORD_n the primitive has.
fn check_texture_coordinates(document: &gltf::Document, findings: &mut Findings) {
    for mesh in document.meshes() {
        for prim in mesh.primitives() {
            let material = prim.material();
            let pbr = material.pbr_metallic_roughness();
            let sets = [
                pbr.base_color_texture().map(|t| ("baseColorTexture", t.tex_coord())),
                pbr.metallic_roughness_texture()
                    .map(|t| ("metallicRoughnessTexture", t.tex_coord())),
                material.normal_texture().map(|t| ("normalTexture", t.tex_coord())),
                material
                    .occlusion_texture()
                    .map(|t| ("occlusionTexture", t.tex_coord())),
                material.emissive_texture().map(|t| ("emissiveTexture", t.tex_coord())),
            ];
            for (binding, set) in sets.into_iter().flatten() {
                if prim.get(&gltf::Semantic::TexCoords(set)).is_none() {
                    findings.add(
                        "MESH_PRIMITIVE_TOO_FEW_TEXCOORDS",
                        format!("/meshes/{}/primitives/{}/material", mesh.index(), prim.index()),
                        format!("the material's {binding} needs TEXCOORD_{set}, which the primitive lacks"),
                    );
                }
            }
        }
    }
}

/// Vertex attributes of different accessors sharing a view need its byteStride (glTF
/// 2.0 final); older exporters put it on the accessor. Read tightly packed, which is the
/// only reading such a file has.
fn check_shared_views_without_stride(document: &gltf::Document, findings: &mut Findings) {
    // The validator names every user of such a view but the lowest-numbered accessor.
    let unstrided = |acc: &gltf::Accessor| acc.view().filter(|v| v.stride().is_none()).map(|v| v.index());
    let mut first_user: HashMap<usize, usize> = HashMap::new();
    for mesh in document.meshes() {
        for prim in mesh.primitives() {
            for (_, acc) in prim.attributes() {
                if let Some(view) = unstrided(&acc) {
                    let first = first_user.entry(view).or_insert(acc.index());
                    *first = (*first).min(acc.index());
                }
            }
        }
    }
    for mesh in document.meshes() {
        for prim in mesh.primitives() {
            for (semantic, acc) in prim.attributes() {
                let Some(view) = unstrided(&acc) else { continue };
                let first = first_user[&view];
                if first != acc.index() {
                    findings.add(
                        "MESH_PRIMITIVE_ACCESSOR_WITHOUT_BYTESTRIDE",
                        format!("/meshes/{}/primitives/{}/attributes/{}", mesh.index(), prim.index(), semantic.to_string()),
                        format!("buffer view {view} is shared by accessors {first} and {} but has no byteStride; read tightly packed", acc.index()),
                    );
                }
            }
        }
    }
}

struct Importer<'a> {
    path: &'a Path,
    base: &'a Path,
    buffers: &'a [gltf::buffer::Data],
    assets: &'a mut Assets,
    /// (glTF texture index, sRGB) → loaded texture; an image used as colour and as data is
    /// uploaded once per encoding.
    textures: HashMap<(usize, bool), TextureHandle>,
    stats: GltfStats,
    findings: &'a mut Findings,
}

impl Importer<'_> {
    /// The mesh's drawable primitives; a primitive with an error is left out and the
    /// error recorded (the load then fails, after every mesh has been checked).
    fn mesh(&mut self, mesh: &gltf::Mesh) -> Vec<(MeshHandle, Material)> {
        let mut out = Vec::new();
        for prim in mesh.primitives() {
            let name = format!(
                "{}#{}",
                mesh.name().unwrap_or(&format!("mesh{}", mesh.index())),
                prim.index()
            );
            let at = format!("/meshes/{}/primitives/{}", mesh.index(), prim.index());
            if prim.morph_targets().len() > 0 {
                self.findings.add(
                    "UNSUPPORTED_FEATURE",
                    format!("{at}/targets"),
                    "morph targets are not evaluated: the base shape is drawn",
                );
            }
            let Some(data) = self.primitive(&prim, &name, &at) else {
                continue;
            };
            self.stats.primitives += 1;
            self.stats.triangles += data.triangle_count();
            let material = self.material(prim.material());
            out.push((self.assets.add_mesh(data), material));
        }
        out
    }

    fn primitive(&mut self, prim: &gltf::Primitive, name: &str, at: &str) -> Option<MeshData> {
        let buffers = self.buffers;
        let reader = prim.reader(|b| buffers.get(b.index()).map(|d| d.0.as_slice()));
        let Some(positions) = reader.read_positions() else {
            self.findings.add(
                "PRIMITIVE_NOT_DRAWN",
                format!("{at}/attributes"),
                format!("primitive {name} has no POSITION"),
            );
            return None;
        };
        let positions: Vec<[f32; 3]> = positions.collect();
        let n = positions.len();
        if positions.iter().flatten().any(|c| !c.is_finite()) {
            let accessor = prim.get(&gltf::Semantic::Positions).map(|a| a.index()).unwrap_or(0);
            self.findings.add(
                "ACCESSOR_INVALID_FLOAT",
                format!("/accessors/{accessor}"),
                format!("primitive {name}: non-finite vertex position"),
            );
            return None;
        }
        let normals: Option<Vec<[f32; 3]>> = reader.read_normals().map(|r| r.collect());
        let uvs: Option<Vec<[f32; 2]>> = reader.read_tex_coords(0).map(|r| r.into_f32().collect());
        let colors: Option<Vec<[f32; 4]>> = reader.read_colors(0).map(|r| r.into_rgba_f32().collect());
        let tangents: Option<Vec<[f32; 4]>> = reader.read_tangents().map(|r| r.collect());
        for (attr, len) in [
            ("NORMAL", normals.as_ref().map(Vec::len)),
            ("TEXCOORD_0", uvs.as_ref().map(Vec::len)),
            ("COLOR_0", colors.as_ref().map(Vec::len)),
            ("TANGENT", tangents.as_ref().map(Vec::len)),
        ] {
            if let Some(len) = len.filter(|&len| len != n) {
                self.findings.add(
                    "MESH_PRIMITIVE_UNEQUAL_ACCESSOR_COUNT",
                    format!("{at}/attributes/{attr}"),
                    format!("primitive {name}: {attr} has {len} elements, POSITION has {n}"),
                );
                return None;
            }
        }
        let raw_indices: Vec<u32> = match reader.read_indices() {
            Some(i) => i.into_u32().collect(),
            None => (0..n as u32).collect(),
        };
        if let Some(bad) = raw_indices.iter().find(|&&i| i as usize >= n) {
            self.findings.add(
                "ACCESSOR_INDEX_OOB",
                format!("{at}/indices"),
                format!("primitive {name}: index {bad} is out of range ({n} vertices)"),
            );
            return None;
        }
        let indices = match prim.mode() {
            Mode::Triangles => raw_indices[..raw_indices.len() / 3 * 3].to_vec(),
            Mode::TriangleStrip => (2..raw_indices.len())
                .flat_map(|i| {
                    // Alternate winding so every strip triangle keeps the strip's orientation.
                    if i % 2 == 0 {
                        [raw_indices[i - 2], raw_indices[i - 1], raw_indices[i]]
                    } else {
                        [raw_indices[i - 1], raw_indices[i - 2], raw_indices[i]]
                    }
                })
                .collect(),
            Mode::TriangleFan => (2..raw_indices.len())
                .flat_map(|i| [raw_indices[0], raw_indices[i - 1], raw_indices[i]])
                .collect(),
            other => {
                self.findings.add(
                    "PRIMITIVE_NOT_DRAWN",
                    format!("{at}/mode"),
                    format!("primitive {name} uses mode {other:?}; only triangles are drawn"),
                );
                return None;
            }
        };

        // Zero-length or non-finite normals would shade as NaN: replace each with the
        // area-weighted normal of the triangles around the vertex, and say so once.
        let findings = &mut *self.findings;
        let normals = normals.map(|mut normals| {
            let bad: Vec<bool> = normals
                .iter()
                .map(|n| {
                    let v = Vec3::from(*n);
                    !v.is_finite() || v.length_squared() < 1e-12
                })
                .collect();
            let count = bad.iter().filter(|b| **b).count();
            if count > 0 {
                findings.add(
                    "NORMALS_REPLACED",
                    format!("{at}/attributes/NORMAL"),
                    format!("primitive {name}: {count} of {n} normals are zero or not finite; using the faces' normals there"),
                );
                let mut sums = vec![Vec3::ZERO; n];
                for tri in indices.chunks_exact(3) {
                    let p = [0, 1, 2].map(|k| Vec3::from(positions[tri[k] as usize]));
                    let area_normal = (p[1] - p[0]).cross(p[2] - p[0]);
                    for &i in tri {
                        sums[i as usize] += area_normal;
                    }
                }
                for i in (0..n).filter(|&i| bad[i]) {
                    normals[i] = sums[i].normalize_or(Vec3::Z).into();
                }
            }
            normals
        });
        let vertex = |i: usize| Vertex {
            position: positions[i],
            normal: normals.as_ref().map(|v| v[i]).unwrap_or([0.0, 0.0, 1.0]),
            uv: uvs.as_ref().map(|v| v[i]).unwrap_or([0.0; 2]),
            color: colors.as_ref().map(|v| v[i]).unwrap_or([1.0; 4]),
            tangent: tangents.as_ref().map(|v| v[i]).unwrap_or([0.0; 4]),
        };
        let has_tangents = tangents.is_some();
        let (vertices, indices) = if normals.is_some() {
            ((0..n).map(vertex).collect(), indices)
        } else {
            // The spec asks for flat normals when none are given: one vertex per corner.
            let mut vertices = Vec::with_capacity(indices.len());
            for tri in indices.chunks_exact(3) {
                let p = [0, 1, 2].map(|k| Vec3::from(positions[tri[k] as usize]));
                let normal = (p[1] - p[0]).cross(p[2] - p[0]).normalize_or(Vec3::Z);
                for &i in tri {
                    let mut v = vertex(i as usize);
                    v.normal = normal.into();
                    vertices.push(v);
                }
            }
            let indices = (0..vertices.len() as u32).collect();
            (vertices, indices)
        };
        Some(MeshData::new(name.to_string(), vertices, indices, has_tangents))
    }

    fn material(&mut self, m: gltf::Material) -> Material {
        if m.index().is_none() {
            return Material::default();
        }
        let pbr = m.pbr_metallic_roughness();
        let base_color_texture = pbr.base_color_texture().map(|info| self.texture(info.texture(), true));
        let normal = m.normal_texture();
        let normal_scale = normal.as_ref().map(|n| n.scale()).unwrap_or(1.0);
        let normal_texture = normal.map(|n| self.texture(n.texture(), false));
        let emissive_strength = m.emissive_strength().unwrap_or(1.0);
        let emissive_texture = m.emissive_texture().map(|info| self.texture(info.texture(), true));
        Material {
            name: m.name().map(str::to_owned),
            base_color: pbr.base_color_factor(),
            base_color_texture,
            metallic: pbr.metallic_factor(),
            roughness: pbr.roughness_factor(),
            emissive: m.emissive_factor().map(|c| c * emissive_strength),
            emissive_texture,
            normal_texture,
            normal_scale,
            transmission: m.transmission().map(|t| t.transmission_factor()).unwrap_or(0.0),
            ior: m.ior().unwrap_or(1.5),
            dispersion: 0.0,
            world_uv_tile: 0.0,
            double_sided: m.double_sided(),
        }
    }

    fn texture(&mut self, texture: gltf::Texture, srgb: bool) -> TextureHandle {
        if let Some(&h) = self.textures.get(&(texture.index(), srgb)) {
            return h;
        }
        let sampler = sampler_desc(&texture.sampler());
        let image = texture.source();
        let what = format!("{} image {}", self.path.display(), image.index());
        let data = self
            .image_bytes(&image)
            .and_then(|bytes| {
                TextureData::decode(&what, &bytes, srgb, sampler).map_err(|e| {
                    let at = format!("/images/{}", image.index());
                    (
                        "IMAGE_DATA_INVALID",
                        at,
                        format!("{e}; drawn with the fallback texture"),
                    )
                })
            })
            .unwrap_or_else(|(code, at, message)| {
                self.findings.add(code, at, message);
                TextureData::fallback(what)
            });
        let h = self.assets.add_texture(data);
        self.textures.insert((texture.index(), srgb), h);
        h
    }

    /// The image's encoded bytes, or the finding that says why there are none.
    fn image_bytes(&self, image: &gltf::Image) -> std::result::Result<Vec<u8>, (&'static str, String, String)> {
        let at = format!("/images/{}", image.index());
        match image.source() {
            gltf::image::Source::View { view, .. } => {
                let data = &self.buffers[view.buffer().index()].0;
                let range = view.offset()..view.offset().saturating_add(view.length());
                data.get(range).map(<[u8]>::to_vec).ok_or_else(|| {
                    let message = format!("buffer view {} is out of range", view.index());
                    (
                        "BUFFER_VIEW_TOO_LONG",
                        format!("/bufferViews/{}", view.index()),
                        message,
                    )
                })
            }
            gltf::image::Source::Uri { uri, .. } => {
                let at = format!("{at}/uri");
                if let Some(payload) = uri.strip_prefix("data:") {
                    // The syntax was checked with the whole file.
                    return gltf_check::data_uri(payload)
                        .map(|(_, bytes)| bytes)
                        .map_err(|e| ("INVALID_URI", at, e));
                }
                let decoded = gltf_check::percent_decode(uri);
                crate::files::inside_project(self.base, Path::new(&decoded))
                    .map_err(|e| e.to_string())
                    .and_then(|file| super::read_asset_file(&file).map_err(|e| e.to_string()))
                    .map_err(|e| ("IO_ERROR", at, format!("{e}; drawn with the fallback texture")))
            }
        }
    }
}

fn sampler_desc(s: &gltf::texture::Sampler) -> SamplerDesc {
    use gltf::texture::{MagFilter, MinFilter, WrappingMode};
    let wrap = |w: WrappingMode| match w {
        WrappingMode::ClampToEdge => Wrap::ClampToEdge,
        WrappingMode::MirroredRepeat => Wrap::MirroredRepeat,
        WrappingMode::Repeat => Wrap::Repeat,
    };
    let mag = match s.mag_filter() {
        Some(MagFilter::Nearest) => Filter::Nearest,
        _ => Filter::Linear,
    };
    let (min, mipmap) = match s.min_filter() {
        Some(MinFilter::Nearest) => (Filter::Nearest, None),
        Some(MinFilter::Linear) => (Filter::Linear, None),
        Some(MinFilter::NearestMipmapNearest) => (Filter::Nearest, Some(Filter::Nearest)),
        Some(MinFilter::LinearMipmapNearest) => (Filter::Linear, Some(Filter::Nearest)),
        Some(MinFilter::NearestMipmapLinear) => (Filter::Nearest, Some(Filter::Linear)),
        Some(MinFilter::LinearMipmapLinear) | None => (Filter::Linear, Some(Filter::Linear)),
    };
    SamplerDesc {
        wrap_u: wrap(s.wrap_s()),
        wrap_v: wrap(s.wrap_t()),
        mag,
        min,
        mipmap,
    }
}

/// Spawns the imported hierarchy under `root`: one entity per node (Name, Transform,
/// Parent, and Light if it has one) and one child entity per primitive (MeshHandle,
/// Material, DrawBounds, Mobility).
pub fn spawn_gltf(
    world: &mut hecs::World,
    assets: &Assets,
    scene: &GltfScene,
    root: hecs::Entity,
    mobility: Mobility,
) -> Vec<hecs::Entity> {
    let mut entities = Vec::with_capacity(scene.nodes.len());
    let mut spawned = Vec::new();
    for node in &scene.nodes {
        let parent = node.parent.map(|p| entities[p]).unwrap_or(root);
        let e = world.spawn((Name(node.name.clone()), node.local, Parent(parent), mobility));
        if let Some(light) = node.light {
            world.insert_one(e, light).expect("entity just spawned");
        }
        entities.push(e);
        spawned.push(e);
        for (i, (mesh, material)) in node.primitives.iter().enumerate() {
            spawned.push(world.spawn((
                Name(format!("{}/{}", node.name, i)),
                Transform::IDENTITY,
                Parent(e),
                *mesh,
                material.clone(),
                crate::components::DrawBounds::new(assets.mesh(*mesh).bounds),
                mobility,
            )));
        }
    }
    spawned
}
