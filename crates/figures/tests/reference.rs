//! One small rasterized reference image per figure, compared with a tolerance.
//!
//! Each figure is rendered by resvg at most 128 pixels a side, with no fonts
//! loaded (so text is left out and the images do not depend on the machine's
//! fonts), and compared with `tests/reference/NAME.png`. After an intended
//! change, regenerate them with `SDFRAY_BLESS=1 cargo test -p sdfray-figures
//! --test reference` and look at the new images before committing them.

use resvg::tiny_skia::{Pixmap, Transform};
use sdfray_figures::{FigureKind, FigureOptions, render};
use std::path::PathBuf;

/// Largest side of a reference image.
const SIDE: f32 = 128.0;

fn rasterize(svg: &str) -> Pixmap {
    let tree = resvg::usvg::Tree::from_str(svg, &resvg::usvg::Options::default()).expect("parses");
    let size = tree.size();
    let k = SIDE / size.width().max(size.height());
    let (w, h) = ((size.width() * k).round() as u32, (size.height() * k).round() as u32);
    let mut pixmap = Pixmap::new(w, h).expect("a pixmap");
    resvg::render(&tree, Transform::from_scale(k, k), &mut pixmap.as_mut());
    pixmap
}

fn reference(kind: FigureKind) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/reference").join(format!("{}.png", kind.name()))
}

/// The mean absolute channel difference (0–255) and the fraction of pixels
/// whose largest channel difference exceeds 48.
fn difference(a: &Pixmap, b: &Pixmap) -> (f64, f64) {
    let (pa, pb) = (a.data(), b.data());
    let mut sum = 0u64;
    let mut bad = 0usize;
    for (x, y) in pa.chunks_exact(4).zip(pb.chunks_exact(4)) {
        let d: Vec<u32> = x.iter().zip(y).map(|(&p, &q)| (p as i32 - q as i32).unsigned_abs()).collect();
        sum += d.iter().map(|&v| v as u64).sum::<u64>();
        if d.iter().any(|&v| v > 48) {
            bad += 1;
        }
    }
    (sum as f64 / pa.len() as f64, bad as f64 / (pa.len() / 4) as f64)
}

#[test]
fn figures_match_their_reference_images() {
    let bless = bless();
    let mut failures = Vec::new();
    for kind in FigureKind::ALL {
        let svg = render(kind, &FigureOptions::default()).unwrap();
        let got = rasterize(&svg);
        assert!(got.width() <= 128 && got.height() <= 128);
        let path = reference(kind);
        if bless {
            got.save_png(&path).expect("write the reference image");
            continue;
        }
        let Ok(want) = Pixmap::load_png(&path) else {
            failures.push(format!("{}: no reference image (run with SDFRAY_BLESS=1)", path.display()));
            continue;
        };
        if (want.width(), want.height()) != (got.width(), got.height()) {
            failures.push(format!(
                "{}: size {}x{} but the figure is {}x{}",
                kind.name(),
                want.width(),
                want.height(),
                got.width(),
                got.height()
            ));
            continue;
        }
        let (mean, bad) = difference(&got, &want);
        if mean > 1.5 || bad > 0.005 {
            let out = std::env::temp_dir().join(format!("sdfray-figure-{}.png", kind.name()));
            let _ = got.save_png(&out);
            failures.push(format!(
                "{}: mean difference {mean:.2}, {:.2}% pixels off (got {})",
                kind.name(),
                bad * 100.0,
                out.display()
            ));
        }
    }
    assert!(failures.is_empty(), "reference images differ:\n{}", failures.join("\n"));
}

/// `SDFRAY_BLESS=1` rewrites the reference files instead of checking them;
/// under CI it is refused, so a CI run always compares.
fn bless() -> bool {
    let on = std::env::var_os("SDFRAY_BLESS").is_some_and(|v| v == "1");
    assert!(!(on && std::env::var_os("CI").is_some()), "SDFRAY_BLESS=1 under CI: the references would not be checked");
    on
}
