//! [`render`]: the image in tiles over all cores.
//!
//! The image is cut into square tiles; rayon hands tiles to worker threads, each
//! with its own packet marcher and shading scratch (no locks on the hot path).
//! A tile generates all its primary rays (every sample of every pixel), marches
//! them through its culled cells ([`crate::cull`]; one packet per cell) or, with
//! pruning off, as one packet, shades the hits in batch passes, and averages the
//! samples. Progress is reported per finished tile; a cancel flag is checked
//! between tiles.
//!
//! Rejected: rows or single pixels as the unit of work (a square tile's rays share
//! culled cells and fill a packet's lanes; a row's or a pixel's would not).

use crate::color;
use crate::error::{Part, RenderError};
use crate::footprint::{Beams, Grid};
use crate::frame::{Frame, Mode, NEAR_RANGE, Stats};
use crate::scene::Compiled;
use crate::shade::{self, Shader};
use glam::{Vec2, Vec3};
use rayon::prelude::*;
use sdfray_march::{Ray, Trace};
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::time::Instant;

/// The largest image side.
pub const MAX_SIDE: u32 = 16_384;
/// The most pixels in one image.
pub const MAX_PIXELS: u64 = 64 * 1024 * 1024;

/// Culling stops splitting a cell once its tape costs this little
/// (`Tape::cost`: its length, a noise op counted as the many ops it takes).
const SHORT_TAPE: usize = 48;

/// What to render.
#[derive(Clone, Debug)]
pub struct RenderOptions {
    /// Width in pixels.
    pub width: u32,
    /// Height in pixels.
    pub height: u32,
    /// What the image shows (non-shaded modes trace primary rays only, 1 spp).
    pub mode: Mode,
    /// Fill the AOV buffers (depth, normal, steps, material) from centre rays.
    pub aovs: bool,
    /// Tile side in pixels, 1 to 256. A tile of more than [`TILE_SAMPLES`]
    /// samples (side² × spp) is halved until it holds that many (memory per
    /// thread stays small at high spp).
    pub tile: u32,
    /// Set to stop the render early (it then returns [`RenderError::Cancelled`]).
    pub cancel: Option<Arc<AtomicBool>>,
    /// Trace primary rays through interval-culled cells with pruned tapes, and stop
    /// shadow and reflection rays at their bundle's proved clear tail (ignored for
    /// distance estimates, which are not conservative).
    pub prune: bool,
}

impl RenderOptions {
    /// Shaded, no AOVs, 32-pixel tiles, pruning on.
    pub fn new(width: u32, height: u32) -> RenderOptions {
        RenderOptions { width, height, mode: Mode::Shaded, aovs: false, tile: 32, cancel: None, prune: true }
    }
}

/// The most samples a tile is rendered with (its side² × samples per pixel): a
/// tile's rays, traces and colours are in memory at once on each thread, about
/// 300 bytes a sample, so a larger tile at a high spp is halved until it holds
/// this many (the default 32-pixel tiles up to 64 spp).
pub const TILE_SAMPLES: u64 = 1 << 16;

/// Check an image size against the limits.
pub fn check_size(width: u32, height: u32) -> Result<(), RenderError> {
    let px = width as u64 * height as u64;
    if width == 0 || height == 0 || width > MAX_SIDE || height > MAX_SIDE || px > MAX_PIXELS {
        return Err(RenderError::Size { width, height, max: MAX_SIDE, max_pixels: MAX_PIXELS });
    }
    Ok(())
}

/// Stratified sub-pixel offset of sample `s` of `n` at pixel `(x, y)`:
/// one jittered point per cell of a near-square grid, deterministic per pixel
/// (`n` of 0 or 1: the pixel's centre; a sample `s` past `n` counts from 0
/// again, so the offset stays inside the pixel).
pub fn sample_offset(x: u32, y: u32, s: u32, n: u32) -> Vec2 {
    if n <= 1 {
        return Vec2::splat(0.5);
    }
    let s = s % n;
    let cols = (n as f32).sqrt().ceil() as u32;
    let rows = n.div_ceil(cols);
    let (cx, cy) = (s % cols, s / cols);
    // a hash of pixel and sample gives the jitter inside the cell
    let mut h = x.wrapping_mul(0x8da6_b343) ^ y.wrapping_mul(0xd816_3841) ^ s.wrapping_mul(0xcb1a_b31f);
    h ^= h >> 13;
    h = h.wrapping_mul(0x5bd1_e995);
    h ^= h >> 15;
    let jx = (h & 0xffff) as f32 / 65_536.0;
    let jy = (h >> 16) as f32 / 65_536.0;
    // (for a count past 65 536 the quotient can round up to 1: the next pixel)
    let below_one = 1.0 - f32::EPSILON / 2.0;
    Vec2::new((cx as f32 + jx) / cols as f32, (cy as f32 + jy) / rows as f32).min(Vec2::splat(below_one))
}

struct TileOut {
    x0: u32,
    y0: u32,
    w: u32,
    h: u32,
    color: Vec<Vec3>,
    depth: Vec<f32>,
    normal: Vec<Vec3>,
    steps: Vec<u32>,
    material: Vec<f32>,
}

/// Render `c` at the options' size; `progress(done, total)` is called per tile.
/// The tiles run on the current rayon pool: render inside a pool's `install`
/// to choose how many threads it takes.
pub fn render(c: &Compiled, o: &RenderOptions, progress: &(dyn Fn(usize, usize) + Sync)) -> Result<Frame, RenderError> {
    check_size(o.width, o.height)?;
    // (what `Compiled` lets change since compile may no longer be valid)
    c.scene.validate()?;
    if !(1..=256).contains(&o.tile) {
        return Err(RenderError::invalid(Part::Options, format!("tile size must be 1 to 256, got {}", o.tile)));
    }
    let start = Instant::now();
    let spp = if o.mode == Mode::Shaded { c.scene.settings.spp } else { 1 };
    // (a tile's samples are in memory at once on every thread, about 300 bytes
    // each: at high spp tiles are halved until one holds at most TILE_SAMPLES,
    // so that 1024 spp on many threads takes megabytes a thread, not hundreds)
    let mut tile = o.tile;
    while tile > 1 && u64::from(tile).pow(2) * u64::from(spp) > TILE_SAMPLES {
        tile /= 2;
    }
    let o = &RenderOptions { tile, ..o.clone() };
    // cut the image into tiles
    let mut tiles = Vec::new();
    for y0 in (0..o.height).step_by(o.tile as usize) {
        for x0 in (0..o.width).step_by(o.tile as usize) {
            tiles.push((x0, y0, o.tile.min(o.width - x0), o.tile.min(o.height - y0)));
        }
    }
    let total = tiles.len();
    let done = AtomicUsize::new(0);
    let cancelled = || o.cancel.as_ref().is_some_and(|f| f.load(Ordering::Relaxed));
    // (cancelled already: not even the culling pass)
    if cancelled() {
        return Err(RenderError::Cancelled);
    }
    let rays = c.scene.camera.rays(o.width, o.height);
    // every render starts with empty tape caches (see `pruned`)
    rayon::broadcast(|_| crate::pruned::clear());
    let full_tape = Arc::new(c.tape.clone());
    // culled, pruned cells for the whole image, bucketed per tile; distance
    // estimates (fractals) are not conservative, so where a ray starts changes
    // what it hits: they are always traced whole
    let conservative = c.scene.field.exactness() != sdfray_field::Exactness::Estimate;
    let prune = o.prune && conservative;
    // a tape already as cheap as a leaf's would be one leaf per tile: culling it only
    // adds bookkeeping (measured 10–20% on `sphere`, `columns` and `twist`); a
    // short tape of noise is dear, and culled (a small box displaced by four
    // octaves over a floor: 10x faster, 0.39 -> 0.037 s at 640x360; `terrain` 1.2x)
    let cull = (prune && full_tape.cost() > SHORT_TAPE).then(|| {
        let s = &c.scene.settings;
        let cs = crate::cull::CullSettings {
            margin: 2.0 * (s.normal_epsilon * 1.75 + s.march.hit_epsilon),
            short_tape: SHORT_TAPE,
            min_px: 16,
            max_cells: 1 << 20,
            depth_ratio: 2.0,
            lazy_px: o.tile * o.tile,
        };
        let range =
            crate::cull::depth_range(&rays, (0, 0, o.width, o.height), &c.scene.field.bounds(), s.march.max_distance);
        let stop = o.cancel.as_deref();
        let work = crate::cull::tile_work(&full_tape, &rays, (o.width, o.height), &tiles, range, (&cs, stop));
        (work, cs)
    });
    if cancelled() {
        return Err(RenderError::Cancelled);
    }
    let budget = AtomicUsize::new(cull.as_ref().map_or(0, |(_, cs)| cs.max_cells));
    let results: Vec<(Option<TileOut>, Stats)> = tiles
        .par_iter()
        .enumerate()
        .map_init(
            || Shader::new(c, prune.then(|| full_tape.clone())),
            |sh, (k, &(x0, y0, w, h))| {
                if cancelled() {
                    return (None, Stats::default());
                }
                sh.stats = Stats::default();
                let cells = cull.as_ref().map(|(work, cs)| Cells { work: &work[k], settings: cs, budget: &budget });
                let t = render_tile(c, o, sh, &rays, cells.as_ref(), spp, (x0, y0, w, h));
                let n = done.fetch_add(1, Ordering::Relaxed) + 1;
                progress(n, total);
                (Some(t), sh.stats)
            },
        )
        .collect();
    if cancelled() {
        return Err(RenderError::Cancelled);
    }
    // assemble the tiles into the frame
    let npx = (o.width * o.height) as usize;
    let mut f = Frame {
        width: o.width,
        height: o.height,
        mode: o.mode,
        color: vec![Vec3::ZERO; npx],
        depth: if o.aovs { vec![f32::INFINITY; npx] } else { Vec::new() },
        normal: if o.aovs { vec![Vec3::ZERO; npx] } else { Vec::new() },
        steps: if o.aovs { vec![0; npx] } else { Vec::new() },
        material: if o.aovs { vec![-1.0; npx] } else { Vec::new() },
        stats: Stats { width: o.width, height: o.height, spp, ..Stats::default() },
    };
    for (tile, st) in results {
        f.stats.add(&st);
        let Some(t) = tile else { return Err(RenderError::Cancelled) };
        // a tile row at a time (a slice copy, not a bounds-checked store per pixel)
        for ty in 0..t.h {
            let src = (ty * t.w) as usize..((ty + 1) * t.w) as usize;
            let at = ((t.y0 + ty) * o.width + t.x0) as usize;
            let dst = at..at + t.w as usize;
            f.color[dst.clone()].copy_from_slice(&t.color[src.clone()]);
            if o.aovs {
                f.depth[dst.clone()].copy_from_slice(&t.depth[src.clone()]);
                f.normal[dst.clone()].copy_from_slice(&t.normal[src.clone()]);
                f.steps[dst.clone()].copy_from_slice(&t.steps[src.clone()]);
                f.material[dst].copy_from_slice(&t.material[src]);
            }
        }
    }
    f.stats.seconds = start.elapsed().as_secs_f64();
    Ok(f)
}

fn render_tile<'t>(
    c: &'t Compiled,
    o: &RenderOptions,
    sh: &mut Shader<'t>,
    cam: &crate::camera::CameraRays,
    cells: Option<&Cells<'_>>,
    spp: u32,
    (x0, y0, w, h): (u32, u32, u32, u32),
) -> TileOut {
    let s = &c.scene.settings;
    let npx = (w * h) as usize;
    // every sample of every pixel of the tile, pixel-major
    let mut rays: Vec<Ray<Vec3>> = Vec::with_capacity(npx * spp as usize);
    for ty in 0..h {
        for tx in 0..w {
            let (px, py) = (x0 + tx, y0 + ty);
            for k in 0..spp {
                rays.push(cam.ray(px, py, sample_offset(px, py, k, spp)));
            }
        }
    }
    // march all primary rays (through culled, pruned cells, or as one packet)
    let need_normals = o.aovs || o.mode != Mode::Depth && o.mode != Mode::Steps;
    let (traces, pre_normals) = primary(c, sh, cam, cells, (x0, y0, w, h), &rays, spp, need_normals);
    for t in &traces {
        sh.stats.rays += 1;
        sh.stats.hits += t.outcome.is_hit() as u64;
        let short = t.outcome == sdfray_march::Outcome::MissMaxSteps;
        sh.stats.out_of_steps += short as u64;
        sh.stats.out_of_steps_near += (short && t.t < NEAR_RANGE * s.march.max_distance) as u64;
        sh.stats.steps += t.steps as u64;
        sh.stats.max_steps = sh.stats.max_steps.max(t.steps);
        sh.stats.evals += t.evals as u64;
    }
    // the centre ray of each pixel, for AOVs and the non-shaded modes
    let (own_rays, own_traces, own_normals) = if spp > 1 && o.aovs {
        let cr: Vec<Ray<Vec3>> = (0..npx as u32).map(|i| cam.ray(x0 + i % w, y0 + i / w, Vec2::splat(0.5))).collect();
        let (ct, cn) = primary(c, sh, cam, cells, (x0, y0, w, h), &cr, 1, true);
        sh.stats.evals += ct.iter().map(|t| t.evals as u64).sum::<u64>();
        (cr, ct, cn)
    } else {
        (Vec::new(), Vec::new(), Vec::new())
    };
    let (centre_rays, centre_traces, centre_normals): (&[Ray<Vec3>], &[Trace], &[Vec3]) =
        if spp == 1 { (&rays, &traces, &pre_normals) } else { (&own_rays, &own_traces, &own_normals) };
    let want_normals = o.aovs || o.mode == Mode::Normals;
    let mut normal = vec![Vec3::ZERO; if want_normals { npx } else { 0 }];
    let mut material = vec![-1.0f32; if o.aovs { npx } else { 0 }];
    if want_normals {
        normal.copy_from_slice(centre_normals);
    }
    if o.aovs {
        let hit: Vec<usize> = (0..centre_traces.len()).filter(|&i| centre_traces[i].outcome.is_hit()).collect();
        let pts: Vec<Vec3> = hit.iter().map(|&i| centre_rays[i].at(centre_traces[i].t)).collect();
        {
            let tags = shade::dominant_tags(c, &mut sh.mat_eval, &pts, centre_traces, &mut sh.stats);
            for (k, &i) in hit.iter().enumerate() {
                material[i] = tags[k];
            }
        }
    }
    let depth: Vec<f32> = if o.aovs || o.mode == Mode::Depth {
        centre_traces.iter().map(|t| if t.outcome.is_hit() { t.t } else { f32::INFINITY }).collect()
    } else {
        Vec::new()
    };
    let steps: Vec<u32> = if o.aovs { centre_traces.iter().map(|t| t.steps).collect() } else { Vec::new() };
    // the image itself
    let color: Vec<Vec3> = match o.mode {
        Mode::Shaded => {
            let beams =
                Beams { cones: rays.iter().map(|r| cam.cone(r, spp)).collect(), grid: Some(Grid::tile(w, h, spp)) };
            let col = sh.shade(c, &rays, &beams, &traces, Some(&pre_normals), 0);
            // average the samples of each pixel
            col.chunks(spp as usize).map(|c| c.iter().copied().sum::<Vec3>() / spp as f32).collect()
        }
        Mode::Depth => {
            let far = s.march.max_distance;
            depth
                .iter()
                .map(|&t| if t.is_finite() { Vec3::splat(1.0 - (t / far).sqrt().min(1.0)) } else { Vec3::ZERO })
                .collect()
        }
        Mode::Normals => normal.iter().map(|n| if *n == Vec3::ZERO { Vec3::ZERO } else { *n * 0.5 + 0.5 }).collect(),
        Mode::Steps => {
            let max = s.march.max_steps as f32;
            // (on a log scale: most rays take a few steps of a budget of hundreds,
            // and a linear scale leaves all but the worst dark blue)
            let span = max.ln_1p();
            centre_traces.iter().map(|t| color::heatmap((t.steps as f32).ln_1p() / span)).collect()
        }
    };
    TileOut { x0, y0, w, h, color, depth, normal, steps, material }
}

/// A tile's share of the culling: its cells in depth order, and what judging
/// more of them needs.
pub(crate) struct Cells<'a> {
    work: &'a [crate::cull::Work],
    settings: &'a crate::cull::CullSettings,
    budget: &'a AtomicUsize,
}

/// Trace primary rays of one tile (`rays` pixel-major, `spp` per pixel): through
/// the tile's culled, pruned cells ([`crate::cull`]) when pruning is on, judging
/// open cells only once a ray reaches them; else as one packet with the full
/// tape. Returns the traces and, if asked, the normal at every hit (zero
/// elsewhere), taken with the tape that traced the hit.
#[allow(clippy::too_many_arguments)]
fn primary<'t>(
    c: &'t Compiled,
    sh: &mut Shader<'t>,
    cam: &crate::camera::CameraRays,
    cells: Option<&Cells<'_>>,
    (x0, y0, w, _h): (u32, u32, u32, u32),
    rays: &[Ray<Vec3>],
    spp: u32,
    want_normals: bool,
) -> (Vec<Trace>, Vec<Vec3>) {
    let s = &c.scene.settings;
    let mut normals = vec![Vec3::ZERO; if want_normals { rays.len() } else { 0 }];
    let Some(cells) = cells else {
        let mut traces = vec![Trace::EMPTY; rays.len()];
        sh.marcher.march(rays, c.lipschitz, &s.march, &mut traces);
        if want_normals {
            let hit: Vec<usize> = (0..rays.len()).filter(|&i| traces[i].outcome.is_hit()).collect();
            let pts: Vec<Vec3> = hit.iter().map(|&i| rays[i].at(traces[i].t)).collect();
            let ns = shade::normals(sh.marcher.evaluator(), &pts, s.normals, s.normal_epsilon, &mut sh.stats);
            for (k, &i) in hit.iter().enumerate() {
                normals[i] = ns[k];
            }
        }
        return (traces, normals);
    };
    // every ray starts as a miss at the far end; cells in depth order refine it
    let mut traces: Vec<Trace> = vec![
        Trace {
            outcome: sdfray_march::Outcome::MissMaxDistance,
            t: s.march.max_distance,
            steps: 0,
            evals: 0,
            distance: f32::INFINITY
        };
        rays.len()
    ];
    let mut t_cur = vec![0.0f32; rays.len()];
    let mut done = vec![false; rays.len()];
    let (mut idx, mut seg) = (Vec::new(), Vec::new());
    // the tile's cells as a stack, nearest on top
    let mut stack: Vec<crate::cull::Work> = cells.work.iter().rev().cloned().collect();
    while let Some(work) = stack.pop() {
        let cell = work.cell;
        // the tile's rays through this cell that are still marching and have not passed it
        let pixel_rays = |px: u32, py: u32| {
            let base = (((py - y0) * w + (px - x0)) * spp) as usize;
            base..base + spp as usize
        };
        let live = |i: usize| !done[i] && t_cur[i] <= cell.tb;
        let reached =
            (cell.y0..cell.y0 + cell.h).any(|py| (cell.x0..cell.x0 + cell.w).any(|px| pixel_rays(px, py).any(&live)));
        // no ray gets here: the cell is never bounded
        if !reached {
            continue;
        }
        // an open cell is judged now: empty, a leaf, or children in its place
        let tape = if work.leaf {
            work.tape
        } else {
            match crate::cull::judge(&work.tape, cam, cell, cells.settings, cells.budget, work.level) {
                crate::cull::Verdict::Empty => continue,
                crate::cull::Verdict::Leaf(t) => t,
                crate::cull::Verdict::Split(t, kids) => {
                    for k in kids {
                        // keep the stack ordered by depth, nearest on top
                        let at = stack.partition_point(|x| x.cell.ta >= k.ta);
                        stack.insert(
                            at,
                            crate::cull::Work { cell: k, tape: t.clone(), level: work.level + 1, leaf: false },
                        );
                    }
                    continue;
                }
            }
        };
        idx.clear();
        seg.clear();
        for py in cell.y0..cell.y0 + cell.h {
            for px in cell.x0..cell.x0 + cell.w {
                for i in pixel_rays(px, py) {
                    if live(i) {
                        idx.push(i);
                        // (the whole ray copied, then its range set: built field by field,
                        // it went through the stack in pieces that stalled store forwarding,
                        // two fifths of this function's time)
                        seg.push(rays[i]);
                        let r = seg.last_mut().expect("just pushed");
                        (r.t_min, r.t_max) = (t_cur[i].max(cell.ta), cell.tb);
                    }
                }
            }
        }
        // march them through the leaf with its pruned tape; the ones that left it go on
        // in the next cell that covers their pixel
        let left = shade::march_piece(
            &tape,
            sdfray_march::End::Overshoot,
            rays,
            &idx,
            &seg,
            c.lipschitz,
            &s.march,
            &mut traces,
            want_normals.then_some((normals.as_mut_slice(), s.normals, s.normal_epsilon)),
            &mut sh.stats,
        );
        for &i in &idx {
            done[i] = true;
        }
        for i in left {
            done[i] = false;
            t_cur[i] = traces[i].t;
        }
    }
    // rays that left every cell: a miss at the far end (or where they stopped)
    for i in 0..rays.len() {
        if !done[i] && traces[i].outcome != sdfray_march::Outcome::Hit {
            traces[i] = Trace {
                outcome: sdfray_march::Outcome::MissMaxDistance,
                t: t_cur[i].max(s.march.max_distance),
                ..traces[i]
            };
        }
    }
    (traces, normals)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn progress_is_called_once_a_tile_up_to_the_total() {
        use std::sync::Mutex;
        let c = crate::scenes::sphere_scene().compile().unwrap();
        // 70×40 in 32-pixel tiles: 3 × 2 tiles, the last row and column partial
        let o = RenderOptions::new(70, 40);
        let calls = Mutex::new(Vec::new());
        render(&c, &o, &|done, total| calls.lock().unwrap().push((done, total))).unwrap();
        let mut calls = calls.into_inner().unwrap();
        calls.sort();
        assert_eq!(calls, (1..=6).map(|n| (n, 6)).collect::<Vec<_>>());
    }

    #[test]
    fn the_steps_view_colours_each_pixel_by_its_steps_on_a_log_scale() {
        // the sphere scene's pixels take 1 to dozens of steps of 64: every one is
        // the heat map at ln(1 + steps) / ln(1 + 64), none on a linear scale
        let mut c = crate::scenes::sphere_scene().compile().unwrap();
        c.settings_mut().march.max_steps = 64;
        let o = RenderOptions { mode: Mode::Steps, aovs: true, ..RenderOptions::new(48, 32) };
        let f = render(&c, &o, &|_, _| {}).unwrap();
        let span = 64f32.ln_1p();
        for (col, &n) in f.color.iter().zip(&f.steps) {
            assert_eq!(*col, color::heatmap((n as f32).ln_1p() / span), "{n} steps");
        }
        let (few, many) = (f.steps.iter().min().unwrap(), f.steps.iter().max().unwrap());
        assert!(*few <= 8 && *many >= 24, "steps {few} to {many}: the view spans the scale");
    }

    #[test]
    fn settings_changed_after_compile_are_errors_not_panics() {
        let good = crate::scenes::sphere_scene().compile().unwrap();
        let o = RenderOptions::new(8, 8);
        assert!(render(&good, &o, &|_, _| {}).is_ok());
        let mut c = good.clone();
        c.settings_mut().spp = 0;
        assert!(
            matches!(render(&c, &o, &|_, _| {}), Err(RenderError::Invalid { part: Part::Settings, reason }) if reason.contains("samples per pixel"))
        );
        let part = |c: &Compiled, o: &RenderOptions| match render(c, o, &|_, _| {}) {
            Err(RenderError::Invalid { part, .. }) => Some(part),
            _ => None,
        };
        let mut c = good.clone();
        c.settings_mut().march.max_steps = 5_000_000;
        assert_eq!(part(&c, &o), Some(Part::Settings));
        let mut c = good.clone();
        c.camera_mut().eye = Vec3::NAN;
        assert_eq!(part(&c, &o), Some(Part::Camera));
        let mut c = good.clone();
        c.lights_mut()[0].intensity = -1.0;
        assert_eq!(part(&c, &o), Some(Part::Light(0)));
        let mut c = good.clone();
        c.set_material(0, crate::Material { reflectivity: 2.0, ..Default::default() });
        assert_eq!(part(&c, &o), Some(Part::Material(0)));
        let mut bad = o.clone();
        bad.tile = 0;
        assert_eq!(part(&good, &bad), Some(Part::Options));
        // a tile of many samples (256² pixels at 1024 spp: 64 million) is halved, not refused
        let mut dense = good.clone();
        dense.settings_mut().spp = crate::settings::MAX_SPP;
        let big = RenderOptions { tile: 256, width: 8, height: 8, ..o.clone() };
        assert_eq!(part(&dense, &big), None);
        // at a high spp the tiles shrink to TILE_SAMPLES: the same frame as with
        // tiles of that size asked for
        let mut many = crate::scenes::by_name("sphere").unwrap();
        many.settings.spp = crate::settings::MAX_SPP;
        let many = many.compile().unwrap();
        let at = |tile| render(&many, &RenderOptions { tile, ..RenderOptions::new(12, 10) }, &|_, _| {}).unwrap().color;
        assert_eq!(at(32), at(8));
        // and a sample count of 0 is the centre, as 1 is; a sample past the
        // count stays inside the pixel (it counts from 0 again)
        assert_eq!(sample_offset(3, 4, 0, 0), Vec2::splat(0.5));
        assert_eq!(sample_offset(0, 0, 5, 2), sample_offset(0, 0, 1, 2));
        for s in 0..40 {
            let o = sample_offset(7, 9, s, 5);
            assert!(o.cmpge(Vec2::ZERO).all() && o.cmplt(Vec2::ONE).all(), "sample {s}: {o}");
        }
        // (so does a cell's last jitter for counts past 65 536, which rounded up to 1)
        for n in [70_000, 1 << 20, u32::MAX] {
            for s in [0, n / 2, n - 1] {
                let o = sample_offset(0, 0, s, n);
                assert!(o.cmpge(Vec2::ZERO).all() && o.cmplt(Vec2::ONE).all(), "sample {s} of {n}: {o}");
            }
        }
    }
}
