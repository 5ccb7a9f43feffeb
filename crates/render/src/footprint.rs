//! [`Cone`] and [`Footprint`]: how wide a ray's sample is where it meets a
//! surface, so that patterns can be filtered over that footprint instead of
//! point-sampled.
//!
//! Each ray carries a cone (Amanatides' ray cones): its width at the origin
//! and how fast it widens per unit of distance, a pixel's share for a camera
//! ray (at least 1/√2 of it, however many samples the pixel has). Where it
//! meets a surface the cone's circular cross-section stretches into an ellipse
//! on the surface, longer by `1 / |n·d|` along the ray's direction;
//! [`Footprint::on_surface`] boxes that ellipse on the world axes,
//! which is what a separable filter of a 3D pattern needs, and gives its
//! size for filters that have no direction. The box is the ellipse's bounding
//! box: where a slanted footprint runs diagonally to the axes it is wider than the
//! footprint, and the checker blurs there more than it must (the price of a
//! filter that is exact and separable).
//!
//! A reflection ray starts with the width its parent had at the mirror. A flat
//! mirror keeps the parent's spread; a curved one turns its normal across the
//! footprint, and the reflected directions fan out by twice that turn (a
//! concave mirror focuses them instead: its turn is taken as a spread all the
//! same, which blurs its reflection more than it must, never less). The turn
//! is measured against the neighbouring samples' hits on the tile's [`Grid`]
//! (one pixel over, the normal turned by so much over so great a separation of
//! the rays), which costs no evaluation of the field.
//!
//! Rejected: ray differentials (two offset rays per ray, carried through every
//! bounce: the same widths for a pixel's square footprint up to the box, at the
//! cost of two more vectors per ray, and the normal's derivative at each mirror,
//! which the field gives only by more evaluations), curvature from the field's
//! Laplacian (four more evaluations a mirror hit, and in `f32` too noisy at the
//! stencil's width), and supersampling alone (64 samples a pixel still alias
//! where a pixel sees hundreds of cells at the horizon, and cost 64 times the
//! rays).

use glam::Vec3;

/// A ray's footprint: `width` at its origin, growing by `spread` per unit of
/// distance along it.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub(crate) struct Cone {
    /// Width at the origin (world units).
    pub width: f32,
    /// Growth of the width per unit of distance.
    pub spread: f32,
}

impl Cone {
    /// The width at distance `t` along the ray.
    #[inline]
    pub fn at(&self, t: f32) -> f32 {
        self.width + self.spread * t.max(0.0)
    }
}

/// A batch's footprints: each ray's cone, and where the rays lie on their tile's
/// grid of samples (`None`: not known, and every mirror is taken as flat).
#[derive(Clone, Debug)]
pub(crate) struct Beams {
    pub cones: Vec<Cone>,
    pub grid: Option<Grid>,
}

/// Where a batch's rays lie on their tile's grid of samples (pixel-major, `spp`
/// to a pixel), so that each ray's neighbours, one pixel over, can be found. A
/// reflection batch keeps its parents' places: its grid has holes where a
/// parent sent no reflection ray.
#[derive(Clone, Debug)]
pub(crate) struct Grid {
    w: usize,
    h: usize,
    spp: usize,
    /// The batch's ray at each sample of the grid (`NONE`: no ray of this batch).
    ray_at: Vec<u32>,
    /// Each ray's sample on the grid.
    sample_of: Vec<u32>,
}

/// No ray of the batch at this sample.
const NONE: u32 = u32::MAX;

impl Grid {
    /// A tile's primary rays: `spp` samples for each of `w × h` pixels, pixel-major.
    pub fn tile(w: u32, h: u32, spp: u32) -> Grid {
        let n = w as usize * h as usize * spp as usize;
        let ids: Vec<u32> = (0..n as u32).collect();
        Grid { w: w as usize, h: h as usize, spp: spp as usize, ray_at: ids.clone(), sample_of: ids }
    }

    /// The grid of a batch whose ray `k` is this batch's ray `parents[k]`.
    pub fn subset(&self, parents: &[usize]) -> Grid {
        let sample_of: Vec<u32> = parents.iter().map(|&i| self.sample_of[i]).collect();
        let mut ray_at = vec![NONE; self.ray_at.len()];
        for (k, &g) in sample_of.iter().enumerate() {
            ray_at[g as usize] = k as u32;
        }
        Grid { w: self.w, h: self.h, spp: self.spp, ray_at, sample_of }
    }

    /// Where ray `ray` lies on the grid: its pixel's column and row, and which
    /// of the pixel's samples it is.
    pub fn place(&self, ray: usize) -> (usize, usize, usize) {
        let g = self.sample_of[ray] as usize;
        let (px, k) = (g / self.spp, g % self.spp);
        (px % self.w, px / self.w, k)
    }

    /// The ray of this batch one pixel over from the place `(x, y, k)` (the same
    /// sample of the neighbouring pixel): along x (`axis` 0) or y (1), to the side
    /// `side` (+1 or −1).
    pub fn neighbour(&self, (x, y, k): (usize, usize, usize), axis: usize, side: isize) -> Option<usize> {
        let (x, y) = if axis == 0 { (x.checked_add_signed(side)?, y) } else { (x, y.checked_add_signed(side)?) };
        if x >= self.w || y >= self.h {
            return None;
        }
        match self.ray_at[(y * self.w + x) * self.spp + k] {
            NONE => None,
            r => Some(r as usize),
        }
    }
}

/// The most a footprint stretches along a surface the ray grazes (`1 / |n·d|`
/// past this is taken as this: a pixel there already spans far more than any
/// pattern's cell, and the filter's average no longer moves).
const MAX_STRETCH: f32 = 1e3;

/// Where a sample's cone meets a surface: the box around its footprint on the
/// world axes, for a separable filter (the checker's), and the footprint's size,
/// for a filter that has no direction (the noise's octaves).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Footprint {
    /// The box's widths along x, y and z (world units).
    pub widths: Vec3,
    /// The geometric mean of the footprint ellipse's two diameters (world units):
    /// the same whichever way the surface is turned.
    pub size: f32,
}

impl Footprint {
    /// A point: no width at all (patterns are sampled, not filtered).
    pub const POINT: Footprint = Footprint { widths: Vec3::ZERO, size: 0.0 };

    /// The footprint of a cone `w` wide meeting a surface of unit normal `n` along
    /// the unit direction `d`: the ellipse with semi-axes `w/(2|n·d|)` along the
    /// ray's direction in the surface, and `w/2` across it. A point for a zero (or
    /// non-finite) width, or a normal or direction with no direction at all; a
    /// normal or direction that is not of unit length is normalized first.
    pub fn on_surface(w: f32, n: Vec3, d: Vec3) -> Footprint {
        let (Some(n), Some(d)) = (n.try_normalize(), d.try_normalize()) else {
            return Footprint::POINT;
        };
        if !(w.is_finite() && w > 0.0) {
            return Footprint::POINT;
        }
        // the box of the ellipse a·cos θ + b·sin θ has the half-extent √(a_k² + b_k²)
        // on axis k, with a = (w/2)·s·u along the ray's direction in the surface u,
        // stretched by s = 1/|n·d|, and b = (w/2)·v across it; as u, v and n are
        // orthonormal, v_k² = 1 − n_k² − u_k², and u = (d − c·n)/√(1 − c²) for
        // c = n·d, so a_k² + b_k² = (w/2)²·(1 − n_k² + (d_k − c·n_k)²/c²): no
        // normalizing, and head on (d = ±n) a circle
        let c = n.dot(d);
        let c2 = (c * c).max(1.0 / (MAX_STRETCH * MAX_STRETCH));
        let slant = d - n * c;
        let e2 = (Vec3::ONE - n * n).max(Vec3::ZERO) + slant * slant / c2;
        Footprint { widths: w * e2.map(f32::sqrt), size: w / c2.sqrt().sqrt() }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_normal_or_direction_of_any_length_is_taken_as_its_direction() {
        let d = Vec3::new(0.3, -1.0, 0.2).normalize();
        let unit = Footprint::on_surface(0.1, Vec3::Y, d);
        let long = Footprint::on_surface(0.1, Vec3::Y * 7.0, d * 0.25);
        assert!((unit.widths - long.widths).abs().max_element() < 1e-6 && (unit.size - long.size).abs() < 1e-6);
        for (n, d) in [(Vec3::ZERO, d), (Vec3::Y, Vec3::ZERO), (Vec3::NAN, d)] {
            assert_eq!(Footprint::on_surface(0.1, n, d), Footprint::POINT, "{n} {d}");
        }
    }

    #[test]
    fn a_footprint_head_on_is_a_disc_and_grazing_it_stretches_along_the_ray() {
        // straight down onto a floor: a disc w across, flat in y
        let f = Footprint::on_surface(0.1, Vec3::Y, -Vec3::Y);
        assert!((f.widths - Vec3::new(0.1, 0.0, 0.1)).abs().max_element() < 1e-6, "{f:?}");
        assert!((f.size - 0.1).abs() < 1e-6, "{f:?}");
        // at 60° from the normal (cos 0.5), toward +z: twice as long along z
        let d = Vec3::new(0.0, -0.5, 0.75f32.sqrt());
        let f = Footprint::on_surface(0.1, Vec3::Y, d);
        assert!((f.widths - Vec3::new(0.1, 0.0, 0.2)).abs().max_element() < 1e-6, "{f:?}");
        assert!((f.size - 0.1 * 2f32.sqrt()).abs() < 1e-6, "{f:?}");
        // (turned about the normal, the same size; the box as wide either way at 45°)
        let turned = Footprint::on_surface(
            0.1,
            Vec3::Y,
            Vec3::new(0.75f32.sqrt() * 0.5f32.sqrt(), -0.5, 0.75f32.sqrt() * 0.5f32.sqrt()),
        );
        assert!((turned.size - f.size).abs() < 1e-6 && (turned.widths.x - turned.widths.z).abs() < 1e-6, "{turned:?}");
        // parallel to the surface: stretched to the limit, not to infinity
        let f = Footprint::on_surface(0.1, Vec3::Y, Vec3::Z);
        assert!(f.widths.is_finite() && (f.widths.z - 0.1 * MAX_STRETCH).abs() < 1e-2, "{f:?}");
        // no width, no footprint
        assert_eq!(Footprint::on_surface(0.0, Vec3::Y, Vec3::Z), Footprint::POINT);
        assert_eq!(Footprint::on_surface(f32::NAN, Vec3::Y, Vec3::Z), Footprint::POINT);
        assert_eq!(Cone { width: 0.5, spread: 0.25 }.at(2.0), 1.0);
    }

    #[test]
    fn a_grid_finds_the_same_sample_one_pixel_over_and_a_subset_keeps_its_places() {
        // 3 × 2 pixels, 2 samples each, pixel-major: ray (y·3 + x)·2 + k
        let g = Grid::tile(3, 2, 2);
        let ray = |x: usize, y: usize, k: usize| (y * 3 + x) * 2 + k;
        // every neighbour: along x to either side, then along y
        let all = |g: &Grid, r: usize| [(0, -1), (0, 1), (1, -1), (1, 1)].map(|(a, s)| g.neighbour(g.place(r), a, s));
        // the middle of the top row, sample 1: both sides along x, below along y
        assert_eq!(all(&g, ray(1, 0, 1)), [Some(ray(0, 0, 1)), Some(ray(2, 0, 1)), None, Some(ray(1, 1, 1))]);
        // a corner has a neighbour on one side of each axis only
        assert_eq!(all(&g, ray(2, 1, 0)), [Some(ray(1, 1, 0)), None, Some(ray(2, 0, 0)), None]);
        // a batch of three of those rays (as reflection rays): numbered in its own
        // order, with holes where the others were
        let sub = g.subset(&[ray(1, 1, 1), ray(0, 0, 1), ray(1, 0, 1)]);
        assert_eq!(all(&sub, 2), [Some(1), None, None, Some(0)]);
        assert_eq!(all(&sub, 0), [None, None, Some(2), None]);
        // (and a subset of that one)
        assert_eq!(all(&sub.subset(&[2, 0]), 1), [None, None, Some(0), None]);
    }

    #[test]
    fn the_box_holds_the_footprint_and_touches_it_on_every_axis() {
        // seeded random surfaces and rays: every point of the stretched ellipse
        // (the cone's circle projected along the ray onto the surface) lies in the
        // box, and on each axis some point comes within 1% of its side
        let mut rnd = crate::seeded::uniform(0xf007_9e17);
        let mut unit = || Vec3::new(rnd() - 0.5, rnd() - 0.5, rnd() - 0.5).normalize_or(Vec3::Y);
        for _ in 0..200 {
            let (n, d) = (unit(), unit());
            if n.dot(d).abs() < 0.05 {
                continue;
            }
            let w = 0.3;
            let half = Footprint::on_surface(w, n, d).widths * 0.5;
            // the circle of radius w/2 across the ray, projected along d onto the plane n·x = 0
            let u = d.any_orthonormal_vector();
            let v = d.cross(u);
            let mut reach = Vec3::ZERO;
            for k in 0..720 {
                let th = k as f32 / 720.0 * std::f32::consts::TAU;
                let c = (u * th.cos() + v * th.sin()) * (0.5 * w);
                let p = c - d * (n.dot(c) / n.dot(d));
                assert!(p.abs().cmple(half * 1.0001 + 1e-6).all(), "n {n}, d {d}: {p} outside ±{half}");
                reach = reach.max(p.abs());
            }
            assert!((reach - half).abs().cmple(half * 0.01 + 1e-5).all(), "n {n}, d {d}: reach {reach} of {half}");
        }
    }
}
