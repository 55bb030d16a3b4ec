//! glTF 2.0 import (the `gltf` crate): meshes (indexed or not, any index type, sparse
//! accessors, strips and fans converted to lists), the node hierarchy (TRS or matrix),
//! metallic-roughness materials with KHR_materials_transmission / _ior / _emissive_strength,
//! base-colour and normal textures with their samplers, vertex colours. Skins, morph targets
//! and animations are not evaluated: the rest pose is loaded and one warning is logged.
//!
//! Every accessor is bounds-checked against its buffer view before it is read, so a
//! malformed file gives an error naming the accessor instead of a panic.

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
/// is the base for relative URIs.
pub fn load_gltf_from_slice(path: &Path, bytes: &[u8], assets: &mut Assets) -> Result<GltfScene> {
    let base = path.parent().unwrap_or(Path::new("."));
    // Parse, pre-check what gltf-json's validator would index without checking (it
    // panics on a POSITION accessor index out of range), then validate.
    // A GLB header whose total length is under its own 12 bytes underflows a subtraction
    // in the gltf crate (a panic with overflow checks; found by fuzzing).
    if let Some(length) = bytes
        .strip_prefix(b"glTF")
        .and_then(|rest| rest.get(4..8))
        .map(|l| u32::from_le_bytes([l[0], l[1], l[2], l[3]]))
    {
        if length < 12 {
            return Err(err(
                path,
                format!("GLB header length {length} is shorter than the header"),
            ));
        }
    }
    let gltf::Gltf { document, blob } =
        gltf::Gltf::from_slice_without_validation(bytes).map_err(|e| err(path, e.to_string()))?;
    let json = document.into_json();
    for (m, mesh) in json.meshes.iter().enumerate() {
        for (p, prim) in mesh.primitives.iter().enumerate() {
            for (semantic, accessor) in &prim.attributes {
                if accessor.value() >= json.accessors.len() {
                    return Err(err(
                        path,
                        format!(
                            "meshes[{m}].primitives[{p}].attributes[{semantic:?}] = {} is out of range ({} accessors)",
                            accessor.value(),
                            json.accessors.len()
                        ),
                    ));
                }
            }
        }
    }
    // gltf's `Image::source` unwraps what the validator leaves unchecked: exactly one of
    // `uri` and `bufferView`, and a `mimeType` with a view (found by fuzzing).
    for (i, image) in json.images.iter().enumerate() {
        let problem = match (&image.uri, &image.buffer_view) {
            (Some(_), None) => None,
            (None, Some(view)) if view.value() >= json.buffer_views.len() => Some(format!(
                "bufferView {} is out of range ({} views)",
                view.value(),
                json.buffer_views.len()
            )),
            (None, Some(_)) if image.mime_type.is_none() => Some("has a bufferView but no mimeType".to_string()),
            (None, Some(_)) => None,
            (Some(_), Some(_)) => Some("has both a uri and a bufferView".to_string()),
            (None, None) => Some("has neither a uri nor a bufferView".to_string()),
        };
        if let Some(problem) = problem {
            return Err(err(path, format!("images[{i}] {problem}")));
        }
    }
    let document = gltf::Document::from_json(json).map_err(|e| err(path, format!("invalid glTF: {e}")))?;

    for ext in document.extensions_required() {
        if !SUPPORTED_REQUIRED_EXTENSIONS.contains(&ext) {
            return Err(err(path, format!("requires unsupported extension `{ext}`")));
        }
    }
    let buffers = load_buffers(path, base, &document, blob)?;
    check_accessors(path, &document, &buffers)?;

    let mut importer = Importer {
        path,
        base,
        buffers: &buffers,
        assets,
        textures: HashMap::new(),
        stats: GltfStats::default(),
        ignored: Vec::new(),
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
        importer.ignored.push("skins");
    }
    if importer.stats.animations > 0 {
        importer.ignored.push("animations");
    }

    // Meshes first (each glTF mesh may be instanced by several nodes).
    let mut meshes: Vec<Vec<(MeshHandle, Material)>> = Vec::new();
    for mesh in document.meshes() {
        meshes.push(importer.mesh(&mesh)?);
    }

    // Hierarchy: the default scene, else the first, else every root node.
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
    let mut visited = vec![false; document.nodes().count()];
    let mut stack: Vec<(gltf::Node, Option<usize>)> = roots.into_iter().rev().map(|n| (n, None)).collect();
    while let Some((node, parent)) = stack.pop() {
        if std::mem::replace(&mut visited[node.index()], true) {
            return Err(err(
                path,
                format!(
                    "node {} is reached twice: the node graph has a cycle or a shared child",
                    node.index()
                ),
            ));
        }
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

    let mut stats = importer.stats;
    let ignored = importer.ignored;
    stats.nodes = nodes.len();
    if !ignored.is_empty() {
        let mut ignored = ignored;
        ignored.dedup();
        log::warn!(
            "{}: {} not supported; loading the rest pose",
            path.display(),
            ignored.join(", ")
        );
    }
    Ok(GltfScene {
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

/// Extensions a file may list as required: the ones whose data this importer reads.
const SUPPORTED_REQUIRED_EXTENSIONS: &[&str] = &[
    "KHR_lights_punctual",
    "KHR_materials_transmission",
    "KHR_materials_ior",
    "KHR_materials_emissive_strength",
];

/// Checks every accessor (and sparse sub-accessor) lies inside its buffer view and every
/// view inside its buffer, so the readers below cannot go out of bounds.
fn check_accessors(path: &Path, document: &gltf::Document, buffers: &[gltf::buffer::Data]) -> Result<()> {
    let check_view = |view: &gltf::buffer::View, what: &str| -> Result<()> {
        let data_len = buffers.get(view.buffer().index()).map(|b| b.0.len()).unwrap_or(0);
        let end = view.offset().checked_add(view.length());
        if end.is_none_or(|end| end > data_len) {
            return Err(err(
                path,
                format!(
                    "{what}: buffer view {} (offset {}, length {}) exceeds buffer {} of {} bytes",
                    view.index(),
                    view.offset(),
                    view.length(),
                    view.buffer().index(),
                    data_len
                ),
            ));
        }
        Ok(())
    };
    let check_range = |view: &gltf::buffer::View,
                       offset: usize,
                       count: usize,
                       elem: usize,
                       stride: usize,
                       what: &str|
     -> Result<()> {
        check_view(view, what)?;
        if stride < elem && count > 1 {
            return Err(err(
                path,
                format!("{what}: byte stride {stride} is smaller than the element size {elem}"),
            ));
        }
        let needed = if count == 0 {
            Some(0)
        } else {
            (count - 1)
                .checked_mul(stride)
                .and_then(|n| n.checked_add(elem))
                .and_then(|n| n.checked_add(offset))
        };
        if needed.is_none_or(|n| n > view.length()) {
            return Err(err(
                path,
                format!("{what}: {count} elements of {elem} bytes (stride {stride}, offset {offset}) exceed buffer view {} of {} bytes", view.index(), view.length()),
            ));
        }
        Ok(())
    };
    for acc in document.accessors() {
        let what = format!("accessor {}", acc.index());
        let elem = acc.size();
        if let Some(view) = acc.view() {
            let stride = view.stride().unwrap_or(elem);
            check_range(&view, acc.offset(), acc.count(), elem, stride, &what)?;
        }
        if let Some(sparse) = acc.sparse() {
            let idx = sparse.indices();
            let idx_size = match idx.index_type() {
                gltf::accessor::sparse::IndexType::U8 => 1,
                gltf::accessor::sparse::IndexType::U16 => 2,
                gltf::accessor::sparse::IndexType::U32 => 4,
            };
            check_range(
                &idx.view(),
                idx.offset(),
                sparse.count(),
                idx_size,
                idx_size,
                &format!("{what} sparse indices"),
            )?;
            let vals = sparse.values();
            check_range(
                &vals.view(),
                vals.offset(),
                sparse.count(),
                elem,
                elem,
                &format!("{what} sparse values"),
            )?;
            // Sparse indices must address elements of the accessor.
            let data = &buffers[idx.view().buffer().index()].0;
            let start = idx.view().offset() + idx.offset();
            for k in 0..sparse.count() {
                let at = start + k * idx_size;
                let i = match idx_size {
                    1 => data[at] as usize,
                    2 => u16::from_le_bytes([data[at], data[at + 1]]) as usize,
                    _ => u32::from_le_bytes([data[at], data[at + 1], data[at + 2], data[at + 3]]) as usize,
                };
                if i >= acc.count() {
                    return Err(err(
                        path,
                        format!("{what}: sparse index {i} is out of range (count {})", acc.count()),
                    ));
                }
            }
        }
    }
    check_attribute_types(path, document)
}

/// The accessor type and component type of every attribute the importer reads, and of
/// the indices, as the glTF spec's attribute table allows (the `gltf` crate's readers
/// assume them: a VEC2 POSITION would be read as VEC3 past its data). Found by fuzzing.
fn check_attribute_types(path: &Path, document: &gltf::Document) -> Result<()> {
    use gltf::accessor::{DataType as C, Dimensions as D};
    use gltf::Semantic;
    for mesh in document.meshes() {
        for prim in mesh.primitives() {
            let what = |attr: &str| format!("meshes[{}].primitives[{}].{attr}", mesh.index(), prim.index());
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
                    return Err(err(
                        path,
                        format!(
                            "{}: accessor {} is {dims:?} of {comp:?}{}, which the glTF spec does not allow for it",
                            what(&format!("attributes[{semantic:?}]")),
                            acc.index(),
                            if normalized { " (normalized)" } else { "" }
                        ),
                    ));
                }
            }
            if let Some(acc) = prim.indices() {
                if acc.dimensions() != D::Scalar || !matches!(acc.data_type(), C::U8 | C::U16 | C::U32) {
                    return Err(err(
                        path,
                        format!(
                            "{}: accessor {} is {:?} of {:?}; indices must be unsigned scalars",
                            what("indices"),
                            acc.index(),
                            acc.dimensions(),
                            acc.data_type()
                        ),
                    ));
                }
            }
        }
    }
    Ok(())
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
    ignored: Vec<&'static str>,
}

impl Importer<'_> {
    fn mesh(&mut self, mesh: &gltf::Mesh) -> Result<Vec<(MeshHandle, Material)>> {
        let mut out = Vec::new();
        for prim in mesh.primitives() {
            let name = format!(
                "{}#{}",
                mesh.name().unwrap_or(&format!("mesh{}", mesh.index())),
                prim.index()
            );
            if prim.morph_targets().len() > 0 && !self.ignored.contains(&"morph targets") {
                self.ignored.push("morph targets");
            }
            let Some(data) = self.primitive(&prim, &name)? else {
                continue;
            };
            self.stats.primitives += 1;
            self.stats.triangles += data.triangle_count();
            let material = self.material(prim.material());
            out.push((self.assets.add_mesh(data), material));
        }
        Ok(out)
    }

    fn primitive(&mut self, prim: &gltf::Primitive, name: &str) -> Result<Option<MeshData>> {
        let path = self.path;
        let buffers = self.buffers;
        let reader = prim.reader(|b| buffers.get(b.index()).map(|d| d.0.as_slice()));
        let Some(positions) = reader.read_positions() else {
            log::warn!("{}: primitive {name} has no POSITION; skipped", path.display());
            return Ok(None);
        };
        let positions: Vec<[f32; 3]> = positions.collect();
        let n = positions.len();
        if positions.iter().flatten().any(|c| !c.is_finite()) {
            return Err(err(path, format!("primitive {name}: non-finite vertex position")));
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
            if len.is_some_and(|len| len != n) {
                return Err(err(
                    path,
                    format!(
                        "primitive {name}: {attr} has {} elements, POSITION has {n}",
                        len.unwrap()
                    ),
                ));
            }
        }
        let raw_indices: Vec<u32> = match reader.read_indices() {
            Some(i) => i.into_u32().collect(),
            None => (0..n as u32).collect(),
        };
        if let Some(bad) = raw_indices.iter().find(|&&i| i as usize >= n) {
            return Err(err(
                path,
                format!("primitive {name}: index {bad} is out of range ({n} vertices)"),
            ));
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
                log::warn!(
                    "{}: primitive {name} uses mode {other:?}; only triangles are drawn, skipped",
                    path.display()
                );
                return Ok(None);
            }
        };

        // Zero-length or non-finite normals would shade as NaN: replace each with the
        // area-weighted normal of the triangles around the vertex, and say so once.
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
                log::warn!(
                    "{}: primitive {name}: {count} of {n} normals are zero or not finite; using the faces' normals there",
                    path.display()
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
        Ok(Some(MeshData::new(name.to_string(), vertices, indices, has_tangents)))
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
        let data = match self.image_bytes(&image) {
            Ok(bytes) => TextureData::decode(&what, &bytes, srgb, sampler),
            Err(e) => Err(e),
        };
        let data = data.unwrap_or_else(|e| {
            log::warn!("{e}; using the fallback texture");
            TextureData::fallback(what)
        });
        let h = self.assets.add_texture(data);
        self.textures.insert((texture.index(), srgb), h);
        h
    }

    fn image_bytes(&self, image: &gltf::Image) -> Result<Vec<u8>> {
        let what = format!("image {}", image.index());
        match image.source() {
            gltf::image::Source::View { view, .. } => {
                let data = &self.buffers[view.buffer().index()].0;
                let range = view.offset()..view.offset().saturating_add(view.length());
                data.get(range).map(<[u8]>::to_vec).ok_or_else(|| {
                    err(
                        self.path,
                        format!("{what}: buffer view {} is out of range", view.index()),
                    )
                })
            }
            gltf::image::Source::Uri { uri, .. } => uri_bytes(self.path, self.base, uri, &what),
        }
    }
}

/// The bytes a glTF URI names: a base64 data URI, or a file relative to the glTF file
/// (read through `read_asset_file`, so a device or a huge file is refused).
fn uri_bytes(path: &Path, base: &Path, uri: &str, what: &str) -> Result<Vec<u8>> {
    if let Some(rest) = uri.strip_prefix("data:") {
        let (header, payload) = rest
            .split_once(',')
            .ok_or_else(|| err(path, format!("{what}: malformed data URI")))?;
        if !header.ends_with(";base64") {
            return Err(err(path, format!("{what}: data URI is not base64")));
        }
        use base64::Engine as _;
        base64::engine::general_purpose::STANDARD
            .decode(payload)
            .map_err(|e| err(path, format!("{what}: bad base64: {e}")))
    } else {
        super::read_asset_file(&base.join(percent_decode(uri))).map_err(|e| err(path, format!("{what}: {e}")))
    }
}

/// Every buffer of the document: the GLB binary chunk or a URI, at least `byteLength`
/// long (padded to a multiple of four, as accessors may read whole words).
fn load_buffers(
    path: &Path,
    base: &Path,
    document: &gltf::Document,
    mut blob: Option<Vec<u8>>,
) -> Result<Vec<gltf::buffer::Data>> {
    document
        .buffers()
        .map(|buffer| {
            let what = format!("buffers[{}]", buffer.index());
            let mut data = match buffer.source() {
                gltf::buffer::Source::Bin => blob
                    .take()
                    .ok_or_else(|| err(path, format!("{what}: names the GLB binary chunk, which is missing")))?,
                gltf::buffer::Source::Uri(uri) => uri_bytes(path, base, uri, &what)?,
            };
            if data.len() < buffer.length() {
                return Err(err(
                    path,
                    format!(
                        "{what}: {} bytes, shorter than its byteLength {}",
                        data.len(),
                        buffer.length()
                    ),
                ));
            }
            data.resize(data.len().next_multiple_of(4), 0);
            Ok(gltf::buffer::Data(data))
        })
        .collect()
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

/// Decodes `%XX` escapes in a relative URI (glTF URIs are RFC 3986 encoded).
fn percent_decode(uri: &str) -> String {
    let bytes = uri.as_bytes();
    let mut out = Vec::with_capacity(bytes.len());
    let mut i = 0;
    while i < bytes.len() {
        if bytes[i] == b'%' && i + 2 < bytes.len() {
            if let Some(v) = std::str::from_utf8(&bytes[i + 1..i + 3])
                .ok()
                .and_then(|h| u8::from_str_radix(h, 16).ok())
            {
                out.push(v);
                i += 3;
                continue;
            }
        }
        out.push(bytes[i]);
        i += 1;
    }
    String::from_utf8_lossy(&out).into_owned()
}

/// Spawns the imported hierarchy under `root`: one entity per node (Name, Transform,
/// Parent, and Light if it has one) and one child entity per primitive (MeshHandle,
/// Material, Mobility).
pub fn spawn_gltf(
    world: &mut hecs::World,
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
                mobility,
            )));
        }
    }
    spawned
}
