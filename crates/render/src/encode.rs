//! Image encoding to bytes: 8-bit sRGB PNG and 32-bit float OpenEXR.
//!
//! Encoders return bytes and never touch the file system (only the binary does
//! IO, and writes atomically). PNG output tone maps shaded frames and applies the
//! sRGB transfer function; EXR output keeps linear floats.
//!
//! Rejected: writing files from the renderer (a library that does IO cannot promise
//! the binary's atomic, all-or-nothing writes, nor serve frames from memory).

use crate::color;
use crate::error::RenderError;
use crate::frame::{Frame, Mode};
use crate::settings::{RenderSettings, Tonemap};
use sdfray_field::multiversion;

/// The frame's colour as display sRGB bytes (RGB, row-major), on the current
/// rayon pool (a 1920×1080 frame is 2 million tone-mapped pixels).
pub fn display_rgb8(f: &Frame, s: &RenderSettings) -> Vec<u8> {
    use rayon::prelude::*;
    let mut out = vec![0u8; f.color.len() * 3];
    // a few thousand pixels at a time, through a buffer that stays in cache
    const CHUNK: usize = 4096;
    f.color.par_chunks(CHUNK).zip(out.par_chunks_mut(CHUNK * 3)).for_each(|(pixels, out)| {
        let flat: Vec<f32> = pixels.iter().flat_map(|c| c.to_array()).collect();
        match f.mode {
            // shaded frames are linear radiance: tone map, then encode (a vectorized
            // pass: libm's `powf` per channel kept the loop scalar)
            Mode::Shaded => display_shaded(&flat, s.tonemap, s.exposure, out),
            // visualization modes already hold display colour
            _ => {
                for (o, v) in out.iter_mut().zip(&flat) {
                    *o = color::to_u8(*v);
                }
            }
        }
    });
    out
}

// `display_shaded(v, ..)`: each linear value tone mapped, sRGB encoded and quantized
multiversion!(fn display_shaded(v: &[f32], tonemap: Tonemap, exposure: f32, out: &mut [u8]) -> () => display_lanes);

#[inline(always)]
fn display_lanes(v: &[f32], tonemap: Tonemap, exposure: f32, out: &mut [u8]) {
    // one loop per curve, the curve a constant in it: no branch in the loop
    #[inline(always)]
    fn pass(v: &[f32], out: &mut [u8], curve: impl Fn(f32) -> f32) {
        // (cut to one length: no bounds checks)
        let v = &v[..out.len()];
        for (o, &x) in out.iter_mut().zip(v) {
            *o = color::to_u8(color::srgb_encode_unit(curve(x)));
        }
    }
    match tonemap {
        Tonemap::Clamp => pass(v, out, |x| color::tonemap1(x, Tonemap::Clamp, exposure)),
        Tonemap::Reinhard => pass(v, out, |x| color::tonemap1(x, Tonemap::Reinhard, exposure)),
        Tonemap::Aces => pass(v, out, |x| color::tonemap1(x, Tonemap::Aces, exposure)),
    }
}

/// How hard PNG encoding works on the file's size.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
#[non_exhaustive]
pub enum PngCompression {
    /// zlib's level 5, for images that are kept (`sdfray render`): on a
    /// 1920×1080 showcase frame 54 ms and 469 kB, where level 6 (the `png`
    /// crate's balanced one) took 114 ms for 449 kB, and level 4 42 ms for 477 kB.
    #[default]
    Balanced,
    /// The `png` crate's fast level (fdeflate): on the same frame 10 ms and
    /// 557 kB, five times faster than `Balanced` for a file a fifth larger; for
    /// frames shown once (the explorer sends one per view change). Measured in
    /// BENCHMARKS.md.
    Fast,
}

/// Encode RGB8 pixels as a PNG (tagged sRGB), compressed [`PngCompression::Balanced`].
pub fn encode_png(width: u32, height: u32, rgb: &[u8]) -> Result<Vec<u8>, RenderError> {
    encode_png_with(width, height, rgb, PngCompression::Balanced)
}

/// Encode RGB8 pixels as a PNG (tagged sRGB), compressed as asked.
pub fn encode_png_with(width: u32, height: u32, rgb: &[u8], c: PngCompression) -> Result<Vec<u8>, RenderError> {
    // (checked: on a 32-bit target the product overflows first)
    if (width as usize).checked_mul(height as usize).and_then(|n| n.checked_mul(3)) != Some(rgb.len()) {
        return Err(RenderError::Encode("pixel buffer does not match the image size".into()));
    }
    let mut bytes = Vec::new();
    {
        let mut enc = png::Encoder::new(&mut bytes, width, height);
        enc.set_color(png::ColorType::Rgb);
        enc.set_depth(png::BitDepth::Eight);
        enc.set_source_srgb(png::SrgbRenderingIntent::Perceptual);
        match c {
            // (the balanced filters, with zlib's level 5)
            PngCompression::Balanced => {
                enc.set_compression(png::Compression::Balanced);
                enc.set_deflate_compression(png::DeflateCompression::Level(5));
            }
            PngCompression::Fast => enc.set_compression(png::Compression::Fast),
        }
        let mut w = enc.write_header().map_err(|e| RenderError::Encode(e.to_string()))?;
        w.write_image_data(rgb).map_err(|e| RenderError::Encode(e.to_string()))?;
    }
    Ok(bytes)
}

/// Decode a PNG into (width, height, RGB8) — for tests and reference images;
/// any bit depth and colour type (16 bits are cut to 8, grey and palette
/// images expanded, alpha dropped).
pub fn decode_png(bytes: &[u8]) -> Result<(u32, u32, Vec<u8>), RenderError> {
    let mut dec = png::Decoder::new(std::io::Cursor::new(bytes));
    dec.set_transformations(png::Transformations::normalize_to_color8());
    let mut r = dec.read_info().map_err(|e| RenderError::Encode(e.to_string()))?;
    let mut buf = vec![0; r.output_buffer_size().ok_or_else(|| RenderError::Encode("png too large".into()))?];
    let info = r.next_frame(&mut buf).map_err(|e| RenderError::Encode(e.to_string()))?;
    buf.truncate(info.buffer_size());
    let rgb = match info.color_type {
        png::ColorType::Rgb => buf,
        png::ColorType::Rgba => buf.chunks(4).flat_map(|p| [p[0], p[1], p[2]]).collect(),
        png::ColorType::Grayscale => buf.iter().flat_map(|&v| [v, v, v]).collect(),
        png::ColorType::GrayscaleAlpha => buf.chunks(2).flat_map(|p| [p[0], p[0], p[0]]).collect(),
        other => return Err(RenderError::Encode(format!("unsupported png colour type {other:?}"))),
    };
    Ok((info.width, info.height, rgb))
}

/// Encode named float channels as a single-layer OpenEXR file, PIZ-compressed
/// (lossless; on a 1920×1080 showcase beauty, 244 ms and 15.8 MB against ZIP's
/// 358 ms and 17.8 MB, and 31 ms and 24.9 MB uncompressed).
pub fn encode_exr(width: u32, height: u32, channels: &[(&str, Vec<f32>)]) -> Result<Vec<u8>, RenderError> {
    use exr::prelude::*;
    // (the exr crate panics on an image of no pixels)
    if width == 0 || height == 0 {
        return Err(RenderError::Encode(format!("an exr needs at least one pixel, got {width}x{height}")));
    }
    if channels.is_empty() {
        return Err(RenderError::Encode("an exr needs at least one channel".into()));
    }
    let n = (width as usize).checked_mul(height as usize);
    if channels.iter().any(|(_, d)| Some(d.len()) != n) {
        return Err(RenderError::Encode("channel does not match the image size".into()));
    }
    let list: SmallVec<[AnyChannel<FlatSamples>; 4]> =
        channels.iter().map(|(name, d)| AnyChannel::new(*name, FlatSamples::F32(d.clone()))).collect();
    let layer = Layer::new(
        (width as usize, height as usize),
        LayerAttributes::default(),
        Encoding { compression: Compression::PIZ, ..Encoding::SMALL_LOSSLESS },
        AnyChannels::sort(list),
    );
    let image = Image::from_layer(layer);
    let mut bytes = std::io::Cursor::new(Vec::new());
    image.write().to_buffered(&mut bytes).map_err(|e| RenderError::Encode(e.to_string()))?;
    Ok(bytes.into_inner())
}

/// The beauty image as linear float RGB EXR: a shaded frame's radiance with the
/// exposure applied, no tone mapping; a visualization mode's display colours
/// (depth, normals, steps) decoded from sRGB, so that a viewer, which encodes
/// the linear values for the screen, shows the PNG's picture. The values
/// themselves are the AOVs ([`aov_exr`]).
pub fn beauty_exr(f: &Frame, s: &RenderSettings) -> Result<Vec<u8>, RenderError> {
    let ch = |i: usize| -> Vec<f32> {
        match f.mode {
            Mode::Shaded => f.color.iter().map(|c| c[i] * s.exposure).collect(),
            _ => f.color.iter().map(|c| color::srgb_decode(c[i])).collect(),
        }
    };
    encode_exr(f.width, f.height, &[("R", ch(0)), ("G", ch(1)), ("B", ch(2))])
}

/// Which AOV to write.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Aov {
    /// `Z`: t of the pixel-centre ray, +∞ on a miss.
    Depth,
    /// `R, G, B`: world-space normal x, y, z (0 on a miss).
    Normal,
    /// `Y`: steps of the primary march.
    Steps,
    /// `Y`: dominant material tag (−1 on a miss).
    Material,
}

impl Aov {
    /// Every AOV.
    pub const ALL: [Aov; 4] = [Aov::Depth, Aov::Normal, Aov::Steps, Aov::Material];

    /// The name used on the command line and in file names.
    pub fn name(self) -> &'static str {
        match self {
            Aov::Depth => "depth",
            Aov::Normal => "normal",
            Aov::Steps => "steps",
            Aov::Material => "material",
        }
    }

    /// Parse a name (its [`name`](Aov::name), or `normals` for the normal).
    pub fn parse(s: &str) -> Option<Aov> {
        // (`normals` too, as `--mode normals` spells it)
        let s = if s == "normals" { "normal" } else { s };
        Aov::ALL.into_iter().find(|a| a.name() == s)
    }
}

/// Encode one AOV of a frame rendered with `aovs: true`.
pub fn aov_exr(f: &Frame, aov: Aov) -> Result<Vec<u8>, RenderError> {
    if f.depth.is_empty() {
        return Err(RenderError::Encode("the frame was rendered without AOVs".into()));
    }
    match aov {
        Aov::Depth => encode_exr(f.width, f.height, &[("Z", f.depth.clone())]),
        Aov::Normal => {
            let ch = |i: usize| f.normal.iter().map(|n| n[i]).collect::<Vec<f32>>();
            encode_exr(f.width, f.height, &[("R", ch(0)), ("G", ch(1)), ("B", ch(2))])
        }
        Aov::Steps => encode_exr(f.width, f.height, &[("Y", f.steps.iter().map(|&s| s as f32).collect())]),
        Aov::Material => encode_exr(f.width, f.height, &[("Y", f.material.clone())]),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The per-pixel display encoding the vectorized pass replaced.
    fn per_pixel(f: &Frame, s: &RenderSettings) -> Vec<u8> {
        let mut out = Vec::new();
        for c in &f.color {
            let d = match f.mode {
                Mode::Shaded => {
                    let t = color::tonemap(*c, s.tonemap, s.exposure);
                    glam::Vec3::new(color::srgb_encode(t.x), color::srgb_encode(t.y), color::srgb_encode(t.z))
                }
                _ => *c,
            };
            out.extend([color::to_u8(d.x), color::to_u8(d.y), color::to_u8(d.z)]);
        }
        out
    }

    #[test]
    fn the_display_pass_is_the_per_pixel_encoding_to_a_level() {
        // more than two chunks, and a ragged last one; bad values among them
        let n = 2 * 4096 + 5;
        let mut next = crate::seeded::uniform(0xd15b);
        let bad = [f32::NAN, f32::INFINITY, -1.0, -0.0, 1e30];
        let color: Vec<glam::Vec3> = (0..n)
            .map(|i| match i % 97 {
                k @ 0..5 => glam::Vec3::new(bad[k], next(), bad[(k + 1) % 5]),
                _ => glam::Vec3::new(next(), next(), next()) * 3.0,
            })
            .collect();
        for mode in [Mode::Shaded, Mode::Depth, Mode::Normals, Mode::Steps] {
            let f = Frame {
                width: n as u32,
                height: 1,
                mode,
                color: color.clone(),
                depth: Vec::new(),
                normal: Vec::new(),
                steps: Vec::new(),
                material: Vec::new(),
                stats: Default::default(),
            };
            for tonemap in [Tonemap::Clamp, Tonemap::Reinhard, Tonemap::Aces] {
                for exposure in [1.0, 0.25, 4.0] {
                    let s = RenderSettings { tonemap, exposure, ..RenderSettings::default() };
                    let (got, want) = (display_rgb8(&f, &s), per_pixel(&f, &s));
                    assert_eq!(got.len(), want.len());
                    let off = got.iter().zip(&want).filter(|(a, b)| a != b).count();
                    let worst = got.iter().zip(&want).map(|(a, b)| a.abs_diff(*b)).max().unwrap_or(0);
                    let what = format!("{mode:?}, {tonemap:?}, exposure {exposure}");
                    // visualization modes exactly; shaded within a level, rarely
                    if mode == Mode::Shaded {
                        assert!(worst <= 1 && off * 1000 <= got.len(), "{what}: {off} bytes off, by up to {worst}");
                    } else {
                        assert_eq!(off, 0, "{what}");
                    }
                }
            }
        }
    }

    #[test]
    fn both_compressions_decode_to_the_same_pixels() {
        // a rendered frame (smooth gradients, a checker floor): what the encoders see
        let c = crate::scenes::showcase().compile().unwrap();
        let f = crate::render(&c, &crate::RenderOptions::new(96, 64), &|_, _| {}).unwrap();
        let rgb = display_rgb8(&f, &c.scene.settings);
        let (small, fast) =
            (encode_png(96, 64, &rgb).unwrap(), encode_png_with(96, 64, &rgb, PngCompression::Fast).unwrap());
        for png in [&small, &fast] {
            assert_eq!(decode_png(png).unwrap(), (96, 64, rgb.clone()));
        }
        // (and a wrong size is an error for both)
        assert!(encode_png_with(97, 64, &rgb, PngCompression::Fast).is_err());
    }

    #[test]
    fn degenerate_inputs_are_errors_not_panics() {
        // an EXR of no channels, or of no pixels, is refused
        assert!(encode_exr(2, 2, &[]).is_err());
        assert!(encode_exr(0, 0, &[("Z", Vec::new())]).is_err());
        assert!(encode_exr(0, 3, &[("Z", Vec::new())]).is_err());
        // a 16-bit PNG decodes to 8 bits a channel, as every other
        let mut bytes = Vec::new();
        {
            let mut enc = png::Encoder::new(&mut bytes, 2, 1);
            enc.set_color(png::ColorType::Rgb);
            enc.set_depth(png::BitDepth::Sixteen);
            let mut w = enc.write_header().unwrap();
            w.write_image_data(&[0xff, 0xff, 0x80, 0x00, 0x00, 0x00, 0x12, 0x34, 0x00, 0x00, 0xff, 0xff]).unwrap();
        }
        assert_eq!(decode_png(&bytes).unwrap(), (2, 1, vec![0xff, 0x80, 0x00, 0x12, 0x00, 0xff]));
        // and grey, grey with alpha and palette PNGs come back as RGB
        for (color, data) in
            [(png::ColorType::Grayscale, vec![7u8, 9]), (png::ColorType::GrayscaleAlpha, vec![7, 1, 9, 2])]
        {
            let mut bytes = Vec::new();
            {
                let mut enc = png::Encoder::new(&mut bytes, 2, 1);
                enc.set_color(color);
                let mut w = enc.write_header().unwrap();
                w.write_image_data(&data).unwrap();
            }
            assert_eq!(decode_png(&bytes).unwrap(), (2, 1, vec![7, 7, 7, 9, 9, 9]), "{color:?}");
        }
    }

    #[test]
    fn an_exr_keeps_every_bit_of_every_float() {
        // (PIZ is lossless: seeded random bit patterns, NaNs with payloads,
        // infinities, −0 and subnormals among them, come back as they went)
        use exr::prelude::*;
        let (w, h) = (37u32, 23u32);
        let mut next = crate::seeded::uniform(0xe3e);
        let special = [f32::NAN, -f32::NAN, f32::from_bits(0x7fc0_1234), f32::INFINITY, -f32::INFINITY, -0.0, 1e-42];
        let mut channel = |k: usize| -> Vec<f32> {
            (0..w * h)
                .map(|i| match (i as usize + k) % 11 {
                    j @ 0..7 => special[j],
                    _ => f32::from_bits((next() * 4_294_967_296.0) as u32),
                })
                .collect()
        };
        let want = [("A", channel(0)), ("B", channel(3))];
        let bytes = encode_exr(w, h, &want).unwrap();
        let image = read()
            .no_deep_data()
            .largest_resolution_level()
            .all_channels()
            .first_valid_layer()
            .all_attributes()
            .from_buffered(std::io::Cursor::new(bytes))
            .unwrap();
        let layer = &image.layer_data;
        for (name, data) in &want {
            let got = layer.channel_data.list.iter().find(|c| c.name == **name).unwrap();
            let FlatSamples::F32(got) = &got.sample_data else { panic!("channel {name} is not f32") };
            let got: Vec<u32> = got.iter().map(|v| v.to_bits()).collect();
            assert_eq!(got, data.iter().map(|v| v.to_bits()).collect::<Vec<_>>(), "channel {name}");
        }
    }

    #[test]
    fn every_aov_parses_by_its_name_and_the_normal_by_the_mode_s_too() {
        for a in Aov::ALL {
            assert_eq!(Aov::parse(a.name()), Some(a));
        }
        assert_eq!(Aov::parse("normals"), Some(Aov::Normal));
        assert_eq!(Aov::parse("depths"), None);
    }
}
