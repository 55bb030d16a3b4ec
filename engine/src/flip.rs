//! Image difference as a person sees it: NVIDIA's FLIP metric (the `nv-flip` crate)
//! between a reference and a test image of the same size. Output: the mean error, the
//! error at a percentile, and the error map coloured with the magma scale. Used by the
//! golden tests and by `game check`'s View and Changes checks.

/// FLIP's summary of an error map.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FlipStats {
    pub mean: f32,
    /// The error at the percentile asked for (0.99: the 99th).
    pub percentile_value: f32,
}

/// FLIP error between two images of the same size; also returns the error map (magma).
pub fn flip(reference: &image::RgbaImage, test: &image::RgbaImage, percentile: f32) -> (FlipStats, image::RgbImage) {
    let rgb = |img: &image::RgbaImage| {
        let data: Vec<u8> = img.pixels().flat_map(|p| [p[0], p[1], p[2]]).collect();
        nv_flip::FlipImageRgb8::with_data(img.width(), img.height(), &data)
    };
    let error = nv_flip::flip(rgb(reference), rgb(test), nv_flip::DEFAULT_PIXELS_PER_DEGREE);
    let mut pool = nv_flip::FlipPool::from_image(&error);
    let stats = FlipStats {
        mean: pool.mean(),
        percentile_value: pool.get_percentile(percentile, false),
    };
    let map = error.apply_color_lut(&nv_flip::magma_lut());
    let map = image::RgbImage::from_raw(map.width(), map.height(), map.to_vec()).expect("FLIP map size");
    (stats, map)
}
