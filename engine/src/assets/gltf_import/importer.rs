//! The conversion of a checked glTF document into the engine's assets: meshes (indices
//! of any type, sparse accessors, strips and fans as lists), materials with their
//! textures and samplers, and the node hierarchy. Input: the document and its buffers;
//! output: the nodes and the handles of what went into `Assets`.

use crate::assets::gltf_check::{self, Findings};
use crate::assets::texture::{Filter, Wrap};
use crate::assets::{Assets, MeshData, SamplerDesc, TextureData, Vertex};
use crate::components::{Material, MeshHandle, TextureHandle};
use glam::Vec3;
use gltf::mesh::Mode;
use std::collections::HashMap;
use std::path::Path;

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

/// What converting one file needs: where it is, its buffers, where the assets go.
pub(super) struct Importer<'a> {
    pub(super) path: &'a Path,
    pub(super) base: &'a Path,
    pub(super) buffers: &'a [gltf::buffer::Data],
    pub(super) assets: &'a mut Assets,
    /// (glTF texture index, sRGB) → loaded texture; an image used as colour and as data is
    /// uploaded once per encoding.
    pub(super) textures: HashMap<(usize, bool), TextureHandle>,
    pub(super) stats: GltfStats,
    pub(super) findings: &'a mut Findings,
}

impl Importer<'_> {
    /// The mesh's drawable primitives; a primitive with an error is left out and the
    /// error recorded (the load then fails, after every mesh has been checked).
    pub(super) fn mesh(&mut self, mesh: &gltf::Mesh) -> Vec<(MeshHandle, Material)> {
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
                    .and_then(|file| crate::files::read_asset_file(&file).map_err(|e| e.to_string()))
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
