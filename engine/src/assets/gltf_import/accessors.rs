//! The accessor checks the importer relies on: every accessor (and sparse sub-accessor)
//! inside its buffer view, attribute types and texture coordinates the engine can read,
//! shared views without a stride. Input: the typed document and the loaded buffers;
//! output: findings, each naming the accessor.

use crate::assets::gltf_check::Findings;
use std::collections::HashMap;

/// Every accessor (and sparse sub-accessor) lies inside its buffer view, with a stride
/// no smaller than its element, so the readers below cannot go out of bounds. Views
/// whose buffer could not be read are skipped: that buffer already has its finding.
pub(super) fn check_accessors(document: &gltf::Document, buffers: &[Option<Vec<u8>>], findings: &mut Findings) {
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
pub(super) fn check_attribute_types(document: &gltf::Document, findings: &mut Findings) {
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
pub(super) fn check_texture_coordinates(document: &gltf::Document, findings: &mut Findings) {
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
pub(super) fn check_shared_views_without_stride(document: &gltf::Document, findings: &mut Findings) {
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
