//! Properties of the local-correction math (docs/techniques.md), on the Rust twin of the
//! WGSL function, and a GPU run of the WGSL function itself checked equal to the twin.

use engine::glam::{EulerRot, Mat4, Quat, Vec3};
use engine::lc::local_correct;
use proptest::prelude::*;
use scene_tests::require_gpu;

/// An oriented box: centre, half extents, rotation; `world_to_box` maps it to [-1, 1]^3.
#[derive(Clone, Copy, Debug)]
struct Box3 {
    center: Vec3,
    half: Vec3,
    rotation: Quat,
}

impl Box3 {
    fn world_to_box(&self) -> Mat4 {
        Mat4::from_scale_rotation_translation(self.half, self.rotation, self.center).inverse()
    }
    /// The point at box coordinates `u` (in [-1, 1]^3).
    fn point(&self, u: Vec3) -> Vec3 {
        self.center + self.rotation * (u * self.half)
    }
}

/// A float in `range`, from an integer grid of 2^20 steps: proptest 1.12's own float
/// sampler trips a debug assertion of its own now and then (a random seed away from
/// failing CI), so floats are made from integers.
fn float(range: std::ops::Range<f32>) -> impl Strategy<Value = f32> {
    const STEPS: u32 = 1 << 20;
    (0..STEPS).prop_map(move |k| range.start + (range.end - range.start) * (k as f32 / STEPS as f32))
}

fn vec3(range: std::ops::Range<f32>) -> impl Strategy<Value = Vec3> {
    (float(range.clone()), float(range.clone()), float(range)).prop_map(|(x, y, z)| Vec3::new(x, y, z))
}

fn any_box() -> impl Strategy<Value = Box3> {
    (vec3(-10.0..10.0), vec3(0.3..6.0), vec3(-3.2..3.2)).prop_map(|(center, half, e)| Box3 {
        center,
        half,
        rotation: Quat::from_euler(EulerRot::YXZ, e.y, e.x, e.z),
    })
}

fn direction() -> impl Strategy<Value = Vec3> {
    vec3(-1.0..1.0)
        .prop_filter("non-zero", |d| d.length() > 0.05)
        .prop_map(|d| d.normalize())
}

/// A box, a point and a bake position inside it, and a direction.
fn case() -> impl Strategy<Value = (Box3, Vec3, Vec3, Vec3)> {
    (any_box(), vec3(-0.95..0.95), vec3(-0.95..0.95), direction())
        .prop_map(|(b, u, c, d)| (b, b.point(u), b.point(c), d))
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(2000))]

    #[test]
    fn the_hit_lies_on_the_box_surface((b, p, c, d) in case()) {
        let h = local_correct(p, d, &b.world_to_box(), c) + c;
        let q = b.world_to_box().transform_point3(h);
        prop_assert!((q.abs().max_element() - 1.0).abs() < 1e-3, "box coords {q:?}");
    }

    #[test]
    fn the_hit_is_ahead_along_the_ray((b, p, c, d) in case()) {
        let h = local_correct(p, d, &b.world_to_box(), c) + c;
        let along = h - p;
        prop_assert!(along.dot(d) >= 0.0, "behind: {along:?} for {d:?}");
        prop_assert!(along.cross(d).length() <= 1e-3 * (1.0 + along.length()), "off the ray: {along:?} for {d:?}");
    }

    #[test]
    fn the_hit_does_not_depend_on_the_bake_position((b, p, c, d) in case(), c2 in vec3(-0.95..0.95)) {
        let c2 = b.point(c2);
        let m = b.world_to_box();
        let h1 = local_correct(p, d, &m, c) + c;
        let h2 = local_correct(p, d, &m, c2) + c2;
        prop_assert!((h1 - h2).length() < 1e-3 * (1.0 + h1.length()), "{h1:?} vs {h2:?}");
    }

    #[test]
    fn an_infinite_box_gives_the_ray_direction(p in vec3(-10.0..10.0), d in direction()) {
        let huge = Box3 { center: p, half: Vec3::splat(1e6), rotation: Quat::IDENTITY };
        let r = local_correct(p, d, &huge.world_to_box(), p);
        prop_assert!((r.normalize() - d).length() < 1e-4, "{r:?} vs {d:?}");
    }

    #[test]
    fn an_oriented_box_equals_the_rotated_axis_aligned_one((b, p, c, d) in case()) {
        let aligned = Box3 { center: Vec3::ZERO, half: b.half, rotation: Quat::IDENTITY };
        let to_local = |v: Vec3| b.rotation.inverse() * (v - b.center);
        let h_obb = local_correct(p, d, &b.world_to_box(), c) + c;
        let (pl, cl, dl) = (to_local(p), to_local(c), b.rotation.inverse() * d);
        let h_aabb = local_correct(pl, dl, &aligned.world_to_box(), cl) + cl;
        let back = b.center + b.rotation * h_aabb;
        prop_assert!((h_obb - back).length() < 1e-3 * (1.0 + h_obb.length()), "{h_obb:?} vs {back:?}");
    }

    #[test]
    fn axis_aligned_rays_are_handled(b in any_box(), u in vec3(-0.9..0.9), axis in 0usize..6) {
        // Zero direction components are the case WGSL needs guarding for.
        let p = b.point(u);
        let local = [Vec3::X, Vec3::NEG_X, Vec3::Y, Vec3::NEG_Y, Vec3::Z, Vec3::NEG_Z][axis];
        let d = b.rotation * local;
        let h = local_correct(p, d, &b.world_to_box(), b.center) + b.center;
        let q = b.world_to_box().transform_point3(h);
        prop_assert!(h.is_finite() && (q.abs().max_element() - 1.0).abs() < 1e-3, "{q:?}");
    }
}

/// One input of the GPU kernel: p, d, C and the world-to-box matrix's columns.
#[repr(C)]
#[derive(Clone, Copy, bytemuck::Pod, bytemuck::Zeroable)]
struct GpuCase {
    p: [f32; 4],
    d: [f32; 4],
    c: [f32; 4],
    m: [[f32; 4]; 4],
}

const KERNEL: &str = r#"
struct Case { p: vec4<f32>, d: vec4<f32>, c: vec4<f32>, m: mat4x4<f32> }
@group(0) @binding(0) var<storage, read> cases: array<Case>;
@group(0) @binding(1) var<storage, read_write> results: array<vec4<f32>>;
@compute @workgroup_size(64)
fn main(@builtin(global_invocation_id) id: vec3<u32>) {
    if (id.x >= arrayLength(&cases)) { return; }
    let c = cases[id.x];
    results[id.x] = vec4<f32>(local_correct(c.p.xyz, c.d.xyz, c.m, c.c.xyz), 0.0);
}
"#;

#[test]
fn the_wgsl_function_equals_the_rust_twin_on_the_gpu() {
    let gpu = require_gpu!();
    use engine::wgpu;
    use engine::wgpu::util::DeviceExt;
    // Deterministic sample of cases, including axis-aligned directions.
    let mut seed = 0x2545_f491_4f6c_dd1du64;
    let mut next = move || {
        seed ^= seed << 13;
        seed ^= seed >> 7;
        seed ^= seed << 17;
        (seed >> 40) as f32 / (1u64 << 24) as f32 * 2.0 - 1.0
    };
    let mut cases = Vec::new();
    let mut inputs = Vec::new();
    for i in 0..512 {
        let b = Box3 {
            center: Vec3::new(next(), next(), next()) * 8.0,
            half: Vec3::new(next(), next(), next()).abs() * 4.0 + Vec3::splat(0.3),
            rotation: Quat::from_euler(EulerRot::YXZ, next() * 3.0, next() * 3.0, next() * 3.0),
        };
        let p = b.point(Vec3::new(next(), next(), next()) * 0.95);
        let c = b.point(Vec3::new(next(), next(), next()) * 0.95);
        let d = if i % 8 == 0 {
            b.rotation * [Vec3::X, Vec3::NEG_Y, Vec3::Z][i / 8 % 3]
        } else {
            Vec3::new(next(), next(), next()).normalize_or(Vec3::Y)
        };
        let m = b.world_to_box();
        cases.push(GpuCase {
            p: p.extend(1.0).into(),
            d: d.extend(0.0).into(),
            c: c.extend(1.0).into(),
            m: m.to_cols_array_2d(),
        });
        inputs.push((p, d, m, c));
    }
    let source = engine::shaders::compose("common/local_correction.wgsl").unwrap() + KERNEL;
    let device = &gpu.device;
    let module = device.create_shader_module(wgpu::ShaderModuleDescriptor {
        label: Some("local correction check"),
        source: wgpu::ShaderSource::Wgsl(source.into()),
    });
    let pipeline = device.create_compute_pipeline(&wgpu::ComputePipelineDescriptor {
        label: Some("local correction check"),
        layout: None,
        module: &module,
        entry_point: Some("main"),
        compilation_options: Default::default(),
        cache: None,
    });
    let input = device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
        label: Some("cases"),
        contents: bytemuck::cast_slice(&cases),
        usage: wgpu::BufferUsages::STORAGE,
    });
    let size = (cases.len() * 16) as u64;
    let output = device.create_buffer(&wgpu::BufferDescriptor {
        label: Some("results"),
        size,
        usage: wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_SRC,
        mapped_at_creation: false,
    });
    let readback = device.create_buffer(&wgpu::BufferDescriptor {
        label: Some("results readback"),
        size,
        usage: wgpu::BufferUsages::COPY_DST | wgpu::BufferUsages::MAP_READ,
        mapped_at_creation: false,
    });
    let group = device.create_bind_group(&wgpu::BindGroupDescriptor {
        label: Some("local correction check"),
        layout: &pipeline.get_bind_group_layout(0),
        entries: &[
            wgpu::BindGroupEntry {
                binding: 0,
                resource: input.as_entire_binding(),
            },
            wgpu::BindGroupEntry {
                binding: 1,
                resource: output.as_entire_binding(),
            },
        ],
    });
    let mut encoder = device.create_command_encoder(&Default::default());
    {
        let mut pass = encoder.begin_compute_pass(&Default::default());
        pass.set_pipeline(&pipeline);
        pass.set_bind_group(0, &group, &[]);
        pass.dispatch_workgroups((cases.len() as u32).div_ceil(64), 1, 1);
    }
    encoder.copy_buffer_to_buffer(&output, 0, &readback, 0, size);
    gpu.queue.submit([encoder.finish()]);
    readback.slice(..).map_async(wgpu::MapMode::Read, |r| r.unwrap());
    gpu.wait_idle();
    let data = readback.slice(..).get_mapped_range().unwrap();
    let results: &[[f32; 4]] = bytemuck::cast_slice(&data);
    let mut worst = 0.0f32;
    for (r, (p, d, m, c)) in results.iter().zip(&inputs) {
        let cpu = local_correct(*p, *d, m, *c);
        let gpu_value = Vec3::new(r[0], r[1], r[2]);
        let err = (gpu_value - cpu).length() / (1.0 + cpu.length());
        worst = worst.max(err);
    }
    eprintln!(
        "WGSL local_correct vs Rust twin over {} cases: worst relative error {worst:.2e}",
        inputs.len()
    );
    assert!(worst < 1e-4, "the WGSL function and its Rust twin disagree: {worst}");
}
