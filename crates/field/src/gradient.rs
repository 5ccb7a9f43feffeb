//! Gradients of a field by finite differences: the surface normal.
//!
//! The article's normal estimate probes the field at small offsets. Three stencils:
//! central differences (6 evaluations, second-order accurate), forward
//! differences (4, reusing the centre value; first order), and the tetrahedron
//! (4 evaluations at the vertices of a tetrahedron, second order: Quilez's
//! favourite). All return the unnormalized gradient divided by the step, so its
//! length is |∇f| (1 near an exact surface).
//!
//! Rejected: automatic differentiation through the tape (a fourth, dual-number
//! evaluator, with every op's derivative written a second time, for what four
//! samples give).

use crate::point::PointEval;
use glam::Vec3;

/// Which finite-difference stencil to use. The default is `Central`, the
/// gradient along each axis on its own (what `sdfray probe` shows); the
/// renderer's default for normals is `Tetrahedron`, as accurate for a unit
/// normal at two thirds of the evaluations.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Default)]
pub enum GradientMethod {
    /// (f(p + εeᵢ) − f(p − εeᵢ)) / 2ε: 6 evaluations.
    #[default]
    Central,
    /// (f(p + εeᵢ) − f(p)) / ε: 4 evaluations.
    Forward,
    /// Σ kᵢ f(p + εkᵢ) / 4ε over the tetrahedron k = (±1, ±1, ±1) with an even
    /// number of minus signs: 4 evaluations.
    Tetrahedron,
}

impl GradientMethod {
    /// Evaluations per gradient.
    pub fn evaluations(self) -> u32 {
        match self {
            GradientMethod::Central => 6,
            GradientMethod::Forward | GradientMethod::Tetrahedron => 4,
        }
    }

    /// The sample offsets (in units of ε) and their weights: the gradient is
    /// `Σ wᵢ · f(p + ε·oᵢ) / ε` per component.
    pub fn stencil(self) -> &'static [(Vec3, Vec3)] {
        const C: [(Vec3, Vec3); 6] = [
            (Vec3::X, Vec3::new(0.5, 0.0, 0.0)),
            (Vec3::NEG_X, Vec3::new(-0.5, 0.0, 0.0)),
            (Vec3::Y, Vec3::new(0.0, 0.5, 0.0)),
            (Vec3::NEG_Y, Vec3::new(0.0, -0.5, 0.0)),
            (Vec3::Z, Vec3::new(0.0, 0.0, 0.5)),
            (Vec3::NEG_Z, Vec3::new(0.0, 0.0, -0.5)),
        ];
        const F: [(Vec3, Vec3); 4] =
            [(Vec3::ZERO, Vec3::new(-1.0, -1.0, -1.0)), (Vec3::X, Vec3::X), (Vec3::Y, Vec3::Y), (Vec3::Z, Vec3::Z)];
        const T: [(Vec3, Vec3); 4] = [
            (Vec3::new(1.0, -1.0, -1.0), Vec3::new(0.25, -0.25, -0.25)),
            (Vec3::new(-1.0, -1.0, 1.0), Vec3::new(-0.25, -0.25, 0.25)),
            (Vec3::new(-1.0, 1.0, -1.0), Vec3::new(-0.25, 0.25, -0.25)),
            (Vec3::new(1.0, 1.0, 1.0), Vec3::new(0.25, 0.25, 0.25)),
        ];
        match self {
            GradientMethod::Central => &C,
            GradientMethod::Forward => &F,
            GradientMethod::Tetrahedron => &T,
        }
    }
}

/// The gradient of the first output at `p`, by `method` with step `eps`.
pub fn gradient(eval: &mut PointEval<'_>, p: Vec3, method: GradientMethod, eps: f32) -> Vec3 {
    // sample the stencil and weight each sample per component
    let mut g = Vec3::ZERO;
    for &(o, w) in method.stencil() {
        g += w * eval.eval(p + o * eps);
    }
    g / eps
}

/// The unit normal at `p` (the normalized gradient; +y where the gradient vanishes).
pub fn normal(eval: &mut PointEval<'_>, p: Vec3, method: GradientMethod, eps: f32) -> Vec3 {
    gradient(eval, p, method, eps).try_normalize().unwrap_or(Vec3::Y)
}
