//! The batch evaluator: many points at once, structure of arrays.
//!
//! Each instruction runs as a tight loop over a block of [`LANES`] points, so the
//! `match` on the opcode is paid once per block, not per point, and LLVM turns
//! every arm into wide vector code. The kernel is compiled three times — AVX-512,
//! AVX2+FMA and baseline — and the widest one the CPU supports is picked once at
//! run time (`is_x86_feature_detected!`). Rejected: `target-cpu=native` in
//! `.cargo/config.toml`, which is simpler but makes every binary non-portable and
//! silently changes the code that tests run on a different machine.

use crate::noise::{self, NoiseKind};
use crate::tape::{Instr, OpCode, Tape};
use std::sync::OnceLock;

/// Points per block: 256 lanes = 16 AVX-512 vectors per op (measured: 64 lanes
/// spent a third of the time decoding ops; 256 amortize it and still fit in L1
/// for the short pruned tapes).
pub const LANES: usize = 256;

/// One register: a block of lanes, aligned to a cache line. With the `Vec`'s default
/// 4-byte alignment the allocator puts blocks 16 or 32 bytes off a line, and then
/// every AVX-512 load and store splits across two lines (about half the speed).
#[derive(Clone, Copy, Debug)]
#[repr(C, align(64))]
struct Block([f32; LANES]);

impl std::ops::Deref for Block {
    type Target = [f32; LANES];
    #[inline(always)]
    fn deref(&self) -> &[f32; LANES] {
        &self.0
    }
}

impl std::ops::DerefMut for Block {
    #[inline(always)]
    fn deref_mut(&mut self) -> &mut [f32; LANES] {
        &mut self.0
    }
}

/// The instruction set the batch kernel was dispatched to.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum SimdLevel {
    /// AVX-512 (F + VL) with FMA.
    Avx512,
    /// AVX2 with FMA.
    Avx2,
    /// The target's baseline (SSE2 on x86-64, or whatever the target has).
    Baseline,
}

impl SimdLevel {
    /// The level's name, as `SDFRAY_SIMD` takes it: `avx512`, `avx2` or `baseline`.
    pub fn name(self) -> &'static str {
        match self {
            SimdLevel::Avx512 => "avx512",
            SimdLevel::Avx2 => "avx2",
            SimdLevel::Baseline => "baseline",
        }
    }

    /// How wide the level is, for comparing levels (baseline 0).
    fn rank(self) -> u8 {
        match self {
            SimdLevel::Avx512 => 2,
            SimdLevel::Avx2 => 1,
            SimdLevel::Baseline => 0,
        }
    }
}

/// The widest level this CPU runs.
pub fn detected_simd_level() -> SimdLevel {
    #[cfg(target_arch = "x86_64")]
    {
        if is_x86_feature_detected!("avx512f")
            && is_x86_feature_detected!("avx512vl")
            && is_x86_feature_detected!("avx2")
            && is_x86_feature_detected!("fma")
        {
            return SimdLevel::Avx512;
        }
        if is_x86_feature_detected!("avx2") && is_x86_feature_detected!("fma") {
            return SimdLevel::Avx2;
        }
    }
    SimdLevel::Baseline
}

/// The SIMD level this process uses (picked once): the CPU's widest, capped by
/// the environment: `SDFRAY_SIMD=avx2` (or `baseline`) runs no wider than that,
/// so that every level's code can be compared on one machine, and
/// `SDFRAY_NO_SIMD` (any value) is `SDFRAY_SIMD=baseline` (names in any case).
/// A cap the CPU lacks, or a name not known, leaves the CPU's own level
/// (`sdfray render --stats json` says which ran).
pub fn simd_level() -> SimdLevel {
    static LEVEL: OnceLock<SimdLevel> = OnceLock::new();
    *LEVEL.get_or_init(|| {
        let detected = detected_simd_level();
        if std::env::var_os("SDFRAY_NO_SIMD").is_some() {
            return SimdLevel::Baseline;
        }
        let cap = std::env::var("SDFRAY_SIMD").ok().and_then(|v| {
            let v = v.trim().to_ascii_lowercase();
            [SimdLevel::Avx512, SimdLevel::Avx2, SimdLevel::Baseline].into_iter().find(|l| l.name() == v)
        });
        match cap {
            Some(c) if c.rank() < detected.rank() => c,
            _ => detected,
        }
    })
}

/// Evaluates a [`Tape`] over many points. Reuse one per thread.
#[derive(Clone, Debug)]
pub struct BatchEval<'t> {
    tape: &'t Tape,
    regs: Vec<Block>,
    level: SimdLevel,
}

thread_local! {
    static POOL: std::cell::RefCell<Vec<Vec<Block>>> = const { std::cell::RefCell::new(Vec::new()) };
}

impl Drop for BatchEval<'_> {
    fn drop(&mut self) {
        let regs = std::mem::take(&mut self.regs);
        // keep a few register files per thread, small ones only
        if regs.capacity() <= 4096 {
            let _ = POOL.try_with(|p| {
                let mut p = p.borrow_mut();
                if p.len() < 8 {
                    p.push(regs);
                }
            });
        }
    }
}

impl<'t> BatchEval<'t> {
    /// An evaluator for `tape`.
    pub fn new(tape: &'t Tape) -> Self {
        // the kernel's safety rests on these: check them once per tape, not per op
        let n = tape.nregs() as u32;
        for ins in tape.instrs() {
            assert!(ins.out < n && ins.a < n && ins.b < n && ins.c < n, "register out of range");
            assert!(ins.out != ins.a && ins.out != ins.b && ins.out != ins.c, "output aliases an operand");
        }
        // reuse a register file from this thread's pool (pruned renders make many
        // short-lived evaluators; fresh 1 KiB blocks each time cost more than the work)
        let mut regs = POOL.with(|p| p.borrow_mut().pop()).unwrap_or_default();
        regs.clear();
        regs.resize(tape.nregs(), Block([0.0; LANES]));
        BatchEval { tape, regs, level: simd_level() }
    }

    /// The tape this evaluator runs.
    pub fn tape(&self) -> &'t Tape {
        self.tape
    }

    /// The first output at each point `(xs[i], ys[i], zs[i])`, written to `out[i]`.
    ///
    /// # Panics
    /// If the four slices differ in length.
    pub fn eval(&mut self, xs: &[f32], ys: &[f32], zs: &[f32], out: &mut [f32]) {
        let n = out.len();
        assert!(xs.len() == n && ys.len() == n && zs.len() == n, "batch slices differ in length");
        let r_out = self.tape.outputs()[0] as usize;
        let mut start = 0;
        while start < n {
            let len = (n - start).min(LANES);
            self.load(start, len, xs, ys, zs);
            self.run_width(len);
            out[start..start + len].copy_from_slice(&self.regs[r_out][..len]);
            start += len;
        }
    }

    /// Every output at each point: `outs[k][i]` is output `k` at point `i`.
    ///
    /// # Panics
    /// If the slices differ in length, `outs` has fewer slices than outputs, or
    /// one of them holds fewer values than there are points.
    pub fn eval_all(&mut self, xs: &[f32], ys: &[f32], zs: &[f32], outs: &mut [&mut [f32]]) {
        let n = xs.len();
        assert!(ys.len() == n && zs.len() == n, "batch slices differ in length");
        assert!(outs.len() >= self.tape.outputs().len(), "one output slice per tape output");
        assert!(outs.iter().all(|o| o.len() >= n), "each output slice holds a value per point");
        let mut start = 0;
        while start < n {
            let len = (n - start).min(LANES);
            self.load(start, len, xs, ys, zs);
            self.run_width(len);
            for (o, &r) in outs.iter_mut().zip(self.tape.outputs()) {
                o[start..start + len].copy_from_slice(&self.regs[r as usize][..len]);
            }
            start += len;
        }
    }

    /// The input registers x, y, z of one block, to be filled by the caller before
    /// [`run_block`](Self::run_block) (the zero-copy path of the packet marcher).
    pub fn block_inputs(&mut self) -> (&mut [f32; LANES], &mut [f32; LANES], &mut [f32; LANES]) {
        let (x, rest) = self.regs.split_at_mut(1);
        let (y, z) = rest.split_at_mut(1);
        (&mut x[0].0, &mut y[0].0, &mut z[0].0)
    }

    /// Run the tape on the first `width` lanes of the input block (rounded up to a
    /// power-of-two count of 16-lane vectors; lanes past `width` hold whatever the
    /// inputs held) and return
    /// the first output's block.
    pub fn run_block(&mut self, width: usize) -> &[f32; LANES] {
        self.run_width(width);
        &self.regs[self.tape.outputs()[0] as usize].0
    }

    fn load(&mut self, start: usize, len: usize, xs: &[f32], ys: &[f32], zs: &[f32]) {
        for (k, src) in [xs, ys, zs].into_iter().enumerate() {
            let block = &mut self.regs[k];
            block[..len].copy_from_slice(&src[start..start + len]);
            // pad with the last point so that padding lanes stay finite
            let last = block[len - 1];
            block[len..].fill(last);
        }
    }

    fn run_width(&mut self, width: usize) {
        let instrs = self.tape.instrs();
        let regs = &mut self.regs[..];
        match self.level {
            #[cfg(target_arch = "x86_64")]
            // SAFETY: the level was chosen by detecting these features on this CPU
            SimdLevel::Avx512 => unsafe { kernel_avx512(instrs, regs, width) },
            #[cfg(target_arch = "x86_64")]
            // SAFETY: as above
            SimdLevel::Avx2 => unsafe { kernel_avx2(instrs, regs, width) },
            _ => kernel(instrs, regs, width),
        }
    }
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx512f,avx512vl,avx2,fma")]
unsafe fn kernel_avx512(instrs: &[Instr], regs: &mut [Block], width: usize) {
    kernel(instrs, regs, width)
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma")]
unsafe fn kernel_avx2(instrs: &[Instr], regs: &mut [Block], width: usize) {
    kernel(instrs, regs, width)
}

/// Run every instruction over the first `width` lanes of one block (`width` is a
/// multiple of 16: whole AVX-512 vectors).
#[inline(always)]
fn kernel(instrs: &[Instr], regs: &mut [Block], width: usize) {
    // round up to a power-of-two count of 16-lane vectors: five copies of the kernel
    match width {
        0..=16 => kernel_n::<16>(instrs, regs),
        17..=32 => kernel_n::<32>(instrs, regs),
        33..=64 => kernel_n::<64>(instrs, regs),
        65..=128 => kernel_n::<128>(instrs, regs),
        _ => kernel_n::<LANES>(instrs, regs),
    }
}

/// The kernel for a compile-time lane count `N` (so every op loop has a constant
/// trip count and fully vectorizes).
#[inline(always)]
fn kernel_n<const N: usize>(instrs: &[Instr], regs: &mut [Block]) {
    let base = regs.as_mut_ptr();
    let n = regs.len();
    for ins in instrs {
        debug_assert!((ins.out as usize) < n && (ins.a as usize) < n && (ins.b as usize) < n && (ins.c as usize) < n);
        // unused operands point at register 0 (x), which is never an output
        debug_assert!(ins.out != ins.a && ins.out != ins.b && ins.out != ins.c);
        // SAFETY: indices are in bounds (checked in `BatchEval::new`), and the register allocator
        // never assigns an instruction's output to one of its operands, so `o` does
        // not alias `a`, `b` or `c` for any operand the op reads.
        let (o, a, b, c) = unsafe {
            (
                &mut *base.add(ins.out as usize),
                &*base.add(ins.a as usize),
                &*base.add(ins.b as usize),
                &*base.add(ins.c as usize),
            )
        };
        let k = ins.fimm();
        macro_rules! map1 {
            ($f:expr) => {
                for i in 0..N {
                    o[i] = $f(a[i]);
                }
            };
        }
        macro_rules! map2 {
            ($f:expr) => {
                for i in 0..N {
                    o[i] = $f(a[i], b[i]);
                }
            };
        }
        match ins.op {
            OpCode::Const => o[..N].fill(k),
            OpCode::Neg => map1!(|x: f32| -x),
            OpCode::Abs => map1!(f32::abs),
            OpCode::Sqrt => map1!(f32::sqrt),
            OpCode::Square => map1!(|x: f32| x * x),
            OpCode::Sin => map1!(crate::math::sin),
            OpCode::Cos => map1!(crate::math::cos),
            OpCode::Floor => map1!(f32::floor),
            OpCode::Sign => map1!(crate::math::sign),
            OpCode::Ln => map1!(crate::math::ln),
            OpCode::Add => map2!(|x: f32, y: f32| x + y),
            OpCode::Sub => map2!(|x: f32, y: f32| x - y),
            OpCode::Mul => map2!(|x: f32, y: f32| x * y),
            OpCode::Div => map2!(|x: f32, y: f32| x / y),
            OpCode::Min => map2!(f32::min),
            OpCode::Max => map2!(f32::max),
            OpCode::Atan2 => map2!(crate::math::atan2),
            OpCode::SmoothMin => map2!(|x: f32, y: f32| crate::math::smooth_min(x, y, k)),
            OpCode::AddC => map1!(|x: f32| x + k),
            OpCode::SubC => map1!(|x: f32| x - k),
            OpCode::RSubC => map1!(|x: f32| k - x),
            OpCode::MulC => map1!(|x: f32| x * k),
            OpCode::DivC => map1!(|x: f32| x / k),
            OpCode::RDivC => map1!(|x: f32| k / x),
            OpCode::MinC => map1!(|x: f32| x.min(k)),
            OpCode::MaxC => map1!(|x: f32| x.max(k)),
            OpCode::Select => {
                for i in 0..N {
                    o[i] = if a[i] >= 0.0 { b[i] } else { c[i] };
                }
            }
            OpCode::Noise(kind) => {
                // (one loop per kind, the noise inlined into it: straight-line lane
                // code the SIMD levels vectorize, `floor` an instruction, where a
                // call per lane took libm's `floorf` and 90% of a displaced frame)
                let seed = ins.imm;
                macro_rules! lanes {
                    ($kind:expr) => {
                        for i in 0..N {
                            o[i] = noise::eval($kind, seed, a[i], b[i], c[i]);
                        }
                    };
                }
                match kind {
                    NoiseKind::Value2 => lanes!(NoiseKind::Value2),
                    NoiseKind::Value3 => lanes!(NoiseKind::Value3),
                    NoiseKind::Perlin2 => lanes!(NoiseKind::Perlin2),
                    NoiseKind::Perlin3 => lanes!(NoiseKind::Perlin3),
                }
            }
            OpCode::Input => {}
        }
    }
}
