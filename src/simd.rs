//! Run-time CPU-feature dispatch for the f32 row kernels (Preetham, Hosek–Wilkie, the
//! display pass): the same Rust source compiled several times, once per instruction set,
//! and the widest one the CPU has chosen at run time. The default `cargo build --release`
//! stays portable (no `-C target-cpu`): the baseline path is what that build targets
//! (SSE2 on x86-64, NEON on aarch64, plain scalar code elsewhere), and the wider paths
//! are separate functions compiled with `#[target_feature]` and only called after
//! `is_x86_feature_detected!` said the CPU has them. Blocks are [`LANES`]
//! = 32 directions, so even the 16-lane AVX-512 path has two independent dependency
//! chains per stage.
//!
//! Every path computes the same formulas in f32; they differ only in vector width and in
//! whether multiply-adds are fused, which moves results by a few ulps, well inside the
//! f32 bounds that `tests/models/fast_path.rs`, `tests/models/hosek_wilkie.rs` and
//! `tests/models/simd_paths.rs` check on each path the machine has.

use std::sync::OnceLock;

/// Directions evaluated together by the block loops of the f32 kernels.
pub const LANES: usize = 32;

/// One compiled instruction-set variant of the f32 kernels.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
#[non_exhaustive]
pub enum SimdPath {
    /// x86-64 with AVX-512 (F, VL, BW, DQ) plus AVX2 and FMA: 16 f32 lanes per register.
    Avx512,
    /// x86-64 with AVX2 and FMA: 8 f32 lanes.
    Avx2Fma,
    /// The portable x86-64 baseline, SSE2: 4 f32 lanes.
    Sse2,
    /// aarch64 baseline, NEON: 4 f32 lanes.
    Neon,
    /// Any other architecture: whatever its baseline target vectorises to.
    Scalar,
}

impl SimdPath {
    /// Every path, widest first.
    pub const ALL: &'static [SimdPath] = &[
        SimdPath::Avx512,
        SimdPath::Avx2Fma,
        SimdPath::Sse2,
        SimdPath::Neon,
        SimdPath::Scalar,
    ];

    /// The name recorded in the provenance (`extras.simd`) and printed by benchmarks.
    pub fn name(self) -> &'static str {
        match self {
            SimdPath::Avx512 => "avx512",
            SimdPath::Avx2Fma => "avx2+fma",
            SimdPath::Sse2 => "sse2",
            SimdPath::Neon => "neon",
            SimdPath::Scalar => "scalar",
        }
    }

    /// Whether this CPU can run the path (detected at run time on x86-64).
    pub fn is_available(self) -> bool {
        match self {
            #[cfg(target_arch = "x86_64")]
            SimdPath::Avx512 => {
                std::is_x86_feature_detected!("avx512f")
                    && std::is_x86_feature_detected!("avx512vl")
                    && std::is_x86_feature_detected!("avx512bw")
                    && std::is_x86_feature_detected!("avx512dq")
                    && std::is_x86_feature_detected!("avx2")
                    && std::is_x86_feature_detected!("fma")
            }
            #[cfg(target_arch = "x86_64")]
            SimdPath::Avx2Fma => {
                std::is_x86_feature_detected!("avx2") && std::is_x86_feature_detected!("fma")
            }
            #[cfg(target_arch = "x86_64")]
            SimdPath::Sse2 => true,
            #[cfg(target_arch = "aarch64")]
            SimdPath::Neon => true,
            #[cfg(not(any(target_arch = "x86_64", target_arch = "aarch64")))]
            SimdPath::Scalar => true,
            #[allow(unreachable_patterns)]
            _ => false,
        }
    }

    /// The paths this CPU can run, widest first.
    pub fn available() -> Vec<SimdPath> {
        Self::ALL
            .iter()
            .copied()
            .filter(|p| p.is_available())
            .collect()
    }

    /// The path the kernels take (decided once): the one given to [`set_override`]
    /// before the first kernel ran, else the fastest this CPU has in
    /// [`SimdPath::PREFERENCE`] order. (The library reads no environment variable; the
    /// `domegen` command passes its `DOMEGEN_SIMD` to [`set_override`].)
    pub fn detected() -> SimdPath {
        *CHOSEN.get_or_init(|| {
            Self::PREFERENCE
                .iter()
                .copied()
                .find(|p| p.is_available())
                .unwrap_or(SimdPath::Scalar)
        })
    }

    /// The path named `name` ([`SimdPath::name`]: `avx512`, `avx2+fma`, `sse2`, `neon`,
    /// `scalar`), whether or not this CPU can run it.
    pub fn from_name(name: &str) -> Option<SimdPath> {
        Self::ALL.iter().copied().find(|p| p.name() == name)
    }

    /// The path named `name` if this CPU can run it; else an error naming the value
    /// and the paths this CPU has.
    pub fn parse(name: &str) -> Result<SimdPath, SimdError> {
        match Self::from_name(name) {
            Some(p) if p.is_available() => Ok(p),
            Some(_) => Err(SimdError::Unavailable {
                name: name.to_string(),
                available: available_names(),
            }),
            None => Err(SimdError::Unknown {
                name: name.to_string(),
                available: available_names(),
            }),
        }
    }

    /// The default order of preference: the widest path first (the AVX-512 Preetham
    /// kernel runs 1.3–1.4× as fast as the AVX2 one on a Xeon, `examples/throughput.rs`).
    /// [`set_override`] (the CLI's `DOMEGEN_SIMD=avx2+fma`) selects AVX2 on CPUs where
    /// 512-bit vectors cost more than they bring.
    pub const PREFERENCE: &'static [SimdPath] = &[
        SimdPath::Avx512,
        SimdPath::Avx2Fma,
        SimdPath::Sse2,
        SimdPath::Neon,
        SimdPath::Scalar,
    ];
}

/// The path of every f32 kernel: set once, by [`set_override`] or by the first
/// [`SimdPath::detected`].
static CHOSEN: OnceLock<SimdPath> = OnceLock::new();

/// The names of the paths this CPU has, widest first, comma-separated.
fn available_names() -> String {
    SimdPath::available()
        .iter()
        .map(|p| p.name())
        .collect::<Vec<_>>()
        .join(", ")
}

/// A SIMD path that cannot be taken.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[non_exhaustive]
pub enum SimdError {
    /// No path has that name.
    #[error(
        "'{name}' is not the name of a SIMD path (avx512, avx2+fma, sse2, neon, scalar); \
         this CPU has {available}"
    )]
    Unknown {
        /// The name asked for.
        name: String,
        /// The paths this CPU has, comma-separated.
        available: String,
    },
    /// The path exists but this CPU lacks its instructions.
    #[error("'{name}' is a SIMD path this CPU cannot run; this CPU has {available}")]
    Unavailable {
        /// The name asked for.
        name: String,
        /// The paths this CPU has, comma-separated.
        available: String,
    },
    /// The kernels already run on another path.
    #[error(
        "'{asked}' comes too late: the kernels already run on {chosen}; set the path \
         before the first sky is evaluated"
    )]
    AlreadyChosen {
        /// The name asked for.
        asked: &'static str,
        /// The path already taken.
        chosen: &'static str,
    },
}

/// Makes every f32 kernel take `path` instead of the fastest this CPU has (e.g.
/// `avx2+fma` on CPUs where 512-bit vectors cost more than they bring). Call it before
/// the first sky is evaluated: the path is decided once, and asking for another one
/// afterwards is [`SimdError::AlreadyChosen`]. A path this CPU cannot run is
/// [`SimdError::Unavailable`].
pub fn set_override(path: SimdPath) -> Result<(), SimdError> {
    if !path.is_available() {
        return Err(SimdError::Unavailable {
            name: path.name().to_string(),
            available: available_names(),
        });
    }
    let chosen = *CHOSEN.get_or_init(|| path);
    if chosen == path {
        Ok(())
    } else {
        Err(SimdError::AlreadyChosen {
            asked: path.name(),
            chosen: chosen.name(),
        })
    }
}

/// The name of the path the f32 kernels take on this machine ([`SimdPath::detected`]):
/// `avx512`, `avx2+fma`, `sse2`, `neon` or `scalar` (recorded as `extras.simd`).
pub fn simd_path() -> &'static str {
    SimdPath::detected().name()
}

/// Code level of a compiled variant, the const parameter of the generic kernels:
/// the portable baseline.
pub const BASE: u8 = 0;
/// Code level: AVX2 + FMA.
pub const AVX2: u8 = 1;
/// Code level: AVX-512 (+ AVX2, FMA).
pub const AVX512: u8 = 2;

/// Generates, for a method `$generic(&self, args)` that is `#[inline(always)]` and
/// generic over `const LEVEL: u8` ([`BASE`], [`AVX2`], [`AVX512`]: fused multiply-adds
/// via [`madd`] above the baseline, AVX-512 shuffles in [`interleave3`]), three
/// dispatching entry points: `$name(&self, args)` on the detected path,
/// `$on(&self, path, args)` on a given path (which must be available; unavailable
/// paths fall back to the baseline), and the `#[target_feature]` variants `$avx512`
/// and `$avx2`.
macro_rules! dispatched {
    (
        $(#[$meta:meta])*
        $vis:vis fn $name:ident / $on:ident / $avx512:ident / $avx2:ident
        (&self $(, $arg:ident : $ty:ty)* $(,)?) => $generic:ident
    ) => {
        $(#[$meta])*
        $vis fn $name(&self $(, $arg: $ty)*) {
            self.$on($crate::simd::SimdPath::detected() $(, $arg)*)
        }

        /// The same on a chosen [`crate::simd::SimdPath`] (the baseline if this CPU
        /// lacks it): for tests and benchmarks that compare paths.
        $vis fn $on(&self, path: $crate::simd::SimdPath $(, $arg: $ty)*) {
            match path {
                #[cfg(target_arch = "x86_64")]
                $crate::simd::SimdPath::Avx512 if path.is_available() => {
                    // SAFETY: the CPU has every feature the variant is compiled for.
                    unsafe { self.$avx512($($arg),*) }
                }
                #[cfg(target_arch = "x86_64")]
                $crate::simd::SimdPath::Avx2Fma if path.is_available() => {
                    // SAFETY: as above.
                    unsafe { self.$avx2($($arg),*) }
                }
                _ => self.$generic::<{ $crate::simd::BASE }>($($arg),*),
            }
        }

        #[cfg(target_arch = "x86_64")]
        #[target_feature(enable = "avx512f,avx512vl,avx512bw,avx512dq,avx2,fma")]
        fn $avx512(&self $(, $arg: $ty)*) {
            self.$generic::<{ $crate::simd::AVX512 }>($($arg),*)
        }

        #[cfg(target_arch = "x86_64")]
        #[target_feature(enable = "avx2,fma")]
        fn $avx2(&self $(, $arg: $ty)*) {
            self.$generic::<{ $crate::simd::AVX2 }>($($arg),*)
        }
    };
}
pub(crate) use dispatched;

/// `a · b + c`, fused (one rounding, one instruction) on the FMA paths, plain on the
/// baseline (where a fused multiply-add would be a libm call).
#[inline(always)]
pub fn madd<const LEVEL: u8>(a: f32, b: f32, c: f32) -> f32 {
    if LEVEL > BASE {
        a.mul_add(b, c)
    } else {
        a * b + c
    }
}

/// Writes planar `[R; LANES], [G; LANES], [B; LANES]` into interleaved `[[R, G, B]; LANES]`
/// (the layout of rows): as one flat loop of constant indices, which compiles to
/// register shuffles rather than scattered stores.
/// On the AVX-512 level it uses two-source permutes (LLVM would otherwise emit
/// scattered stores there).
#[inline(always)]
pub fn interleave3<const LEVEL: u8>(planar: &[[f32; LANES]; 3], out: &mut [[f32; 3]]) {
    const N: usize = 3 * LANES;
    let out: &mut [[f32; 3]; LANES] = out.try_into().expect("a block of LANES");
    let flat: &mut [f32; N] = out.as_flattened_mut().try_into().expect("3·LANES floats");
    #[cfg(target_arch = "x86_64")]
    if LEVEL == AVX512 && LANES.is_multiple_of(16) {
        // SAFETY: LEVEL AVX512 is only instantiated inside functions compiled with
        // `avx512f`, called after run-time detection; loads and stores are unaligned
        // on arrays of exactly 16 floats.
        unsafe { interleave3_avx512(planar, flat) };
        return;
    }
    #[cfg(target_arch = "x86_64")]
    if LEVEL == AVX2 && LANES.is_multiple_of(8) {
        // SAFETY: LEVEL AVX2 is only instantiated inside functions compiled with `avx2`,
        // called after run-time detection.
        unsafe { interleave3_avx2(planar, flat) };
        return;
    }
    let mut tmp = [0.0f32; N];
    for i in 0..N {
        tmp[i] = planar[i % 3][i / 3];
    }
    *flat = tmp;
}

/// The inverse of [`interleave3`]: interleaved `[[R, G, B]; LANES]` into planar
/// `[R; LANES], [G; LANES], [B; LANES]`, by register shuffles on the AVX2 and AVX-512
/// levels.
#[inline(always)]
pub fn deinterleave3<const LEVEL: u8>(block: &[[f32; 3]; LANES]) -> [[f32; LANES]; 3] {
    let flat: &[f32; 3 * LANES] = block.as_flattened().try_into().expect("3·LANES floats");
    let mut planar = [[0.0f32; LANES]; 3];
    #[cfg(target_arch = "x86_64")]
    if LEVEL >= AVX2 && LANES.is_multiple_of(8) {
        // SAFETY: levels above the baseline are only instantiated inside functions
        // compiled with `avx2`, called after run-time detection.
        unsafe { deinterleave3_avx2(flat, &mut planar) };
        return planar;
    }
    for l in 0..LANES {
        for c in 0..3 {
            planar[c][l] = block[l][c];
        }
    }
    planar
}

/// The AVX2 (de)interleave, 8 directions per step: the triples
/// `[r0 g0 b0 r1 g1 b1 r2 g2 | b2 r3 g3 b3 r4 g4 b4 r5 | g5 b5 r6 g6 b6 r7 g7 b7]` are
/// blends of the channels permuted by `PERM[c]` (lane j of permuted channel c is lane
/// `PERM[c][j]` of channel c), e.g. R permuted is `[r0 r3 r6 r1 r4 r7 r2 r5]`, whose
/// lanes 0, 3, 6 fill output 0, lanes 1, 4, 7 output 1 and lanes 2, 5 output 2.
#[cfg(target_arch = "x86_64")]
const PERM: [[i32; 8]; 3] = [
    [0, 3, 6, 1, 4, 7, 2, 5],
    [5, 0, 3, 6, 1, 4, 7, 2],
    [2, 5, 0, 3, 6, 1, 4, 7],
];
/// Inverses of [`PERM`]: `PERM_INV[c][PERM[c][j]] = j`.
#[cfg(target_arch = "x86_64")]
const PERM_INV: [[i32; 8]; 3] = [
    [0, 3, 6, 1, 4, 7, 2, 5],
    [1, 4, 7, 2, 5, 0, 3, 6],
    [2, 5, 0, 3, 6, 1, 4, 7],
];

/// [`interleave3`] with AVX2 permutes and blends: per 8 directions three lane
/// permutes (one per channel, [`PERM`]) and two blends per output vector.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
#[inline]
unsafe fn interleave3_avx2(planar: &[[f32; LANES]; 3], flat: &mut [f32]) {
    use std::arch::x86_64::*;
    let idx = PERM.map(|p| _mm256_loadu_si256(p.as_ptr().cast()));
    for g in 0..LANES / 8 {
        let r = _mm256_permutevar8x32_ps(_mm256_loadu_ps(planar[0].as_ptr().add(8 * g)), idx[0]);
        let gr = _mm256_permutevar8x32_ps(_mm256_loadu_ps(planar[1].as_ptr().add(8 * g)), idx[1]);
        let b = _mm256_permutevar8x32_ps(_mm256_loadu_ps(planar[2].as_ptr().add(8 * g)), idx[2]);
        // Output 0: R at 0, 3, 6; G at 1, 4, 7; B at 2, 5.
        let o0 = _mm256_blend_ps::<0b0010_0100>(_mm256_blend_ps::<0b1001_0010>(r, gr), b);
        // Output 1: B at 0, 3, 6; R at 1, 4, 7; G at 2, 5.
        let o1 = _mm256_blend_ps::<0b0010_0100>(_mm256_blend_ps::<0b1001_0010>(b, r), gr);
        // Output 2: G at 0, 3, 6; B at 1, 4, 7; R at 2, 5.
        let o2 = _mm256_blend_ps::<0b0010_0100>(_mm256_blend_ps::<0b1001_0010>(gr, b), r);
        let out = flat.as_mut_ptr().add(24 * g);
        _mm256_storeu_ps(out, o0);
        _mm256_storeu_ps(out.add(8), o1);
        _mm256_storeu_ps(out.add(16), o2);
    }
}

/// [`deinterleave3`] with AVX2 blends and permutes (the steps of [`interleave3_avx2`]
/// reversed).
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
#[inline]
unsafe fn deinterleave3_avx2(flat: &[f32], planar: &mut [[f32; LANES]; 3]) {
    use std::arch::x86_64::*;
    let inv = PERM_INV.map(|p| _mm256_loadu_si256(p.as_ptr().cast()));
    for g in 0..LANES / 8 {
        let p = flat.as_ptr().add(24 * g);
        let (i0, i1, i2) = (
            _mm256_loadu_ps(p),
            _mm256_loadu_ps(p.add(8)),
            _mm256_loadu_ps(p.add(16)),
        );
        // R: positions 0, 3, 6 of input 0; 1, 4, 7 of input 1; 2, 5 of input 2.
        let r = _mm256_blend_ps::<0b0010_0100>(_mm256_blend_ps::<0b1001_0010>(i0, i1), i2);
        // G: 1, 4, 7 of input 0; 2, 5 of input 1; 0, 3, 6 of input 2.
        let gr = _mm256_blend_ps::<0b0010_0100>(_mm256_blend_ps::<0b1001_0010>(i2, i0), i1);
        // B: 2, 5 of input 0; 0, 3, 6 of input 1; 1, 4, 7 of input 2.
        let b = _mm256_blend_ps::<0b0010_0100>(_mm256_blend_ps::<0b1001_0010>(i1, i2), i0);
        _mm256_storeu_ps(
            planar[0].as_mut_ptr().add(8 * g),
            _mm256_permutevar8x32_ps(r, inv[0]),
        );
        _mm256_storeu_ps(
            planar[1].as_mut_ptr().add(8 * g),
            _mm256_permutevar8x32_ps(gr, inv[1]),
        );
        _mm256_storeu_ps(
            planar[2].as_mut_ptr().add(8 * g),
            _mm256_permutevar8x32_ps(b, inv[2]),
        );
    }
}

/// Runs a block kernel over a row: `out[j]` gets lane `j mod LANES` of the block
/// expression evaluated with `$h: &[f32; LANES]` bound to the block of `input` holding
/// `j`, the last partial block padded with zeros (its extra lanes are computed and
/// dropped); `n = min(input.len(), out.len())`. A macro rather than a function taking a
/// closure, so the body is inlined into each `#[target_feature]` variant and compiled
/// for its instruction set.
macro_rules! for_blocks {
    ($input:expr, $out:expr, |$h:ident| $block:expr) => {{
        use $crate::simd::LANES;
        let (input, out): (&[f32], &mut [[f32; 3]]) = ($input, $out);
        let n = input.len().min(out.len());
        let (input, out) = (&input[..n], &mut out[..n]);
        let mut blocks_in = input.chunks_exact(LANES);
        let mut blocks_out = out.chunks_exact_mut(LANES);
        for (i, o) in (&mut blocks_in).zip(&mut blocks_out) {
            let $h: &[f32; LANES] = i.try_into().expect("exact chunk");
            $crate::simd::interleave3::<LEVEL>(&$block, o);
        }
        let rest_in = blocks_in.remainder();
        let rest_out = blocks_out.into_remainder();
        if !rest_in.is_empty() {
            let mut padded = [0.0f32; LANES];
            padded[..rest_in.len()].copy_from_slice(rest_in);
            let $h = &padded;
            let mut full = [[0.0f32; 3]; LANES];
            $crate::simd::interleave3::<LEVEL>(&$block, &mut full);
            rest_out.copy_from_slice(&full[..rest_out.len()]);
        }
    }};
}
pub(crate) use for_blocks;

/// The index tables of [`interleave3_avx512`] for output vector k (elements 16k … 16k + 15
/// of the interleaved block): the R and G lanes (R lane l as l, G lane l as 16 + l) for
/// the two-source permute, the B lanes, and the mask of the B positions. Element
/// i = 16k + l comes from channel i mod 3, lane ⌊i / 3⌋. Computed at compile time.
#[cfg(target_arch = "x86_64")]
const AVX512_INTERLEAVE: [([i32; 16], [i32; 16], u16); 3] = {
    let mut tables = [([0i32; 16], [0i32; 16], 0u16); 3];
    let mut k = 0;
    while k < 3 {
        let mut l = 0;
        while l < 16 {
            let i = 16 * k + l;
            let lane = (i / 3) as i32;
            match i % 3 {
                0 => tables[k].0[l] = lane,
                1 => tables[k].0[l] = 16 + lane,
                _ => {
                    tables[k].1[l] = lane;
                    tables[k].2 |= 1 << l;
                }
            }
            l += 1;
        }
        k += 1;
    }
    tables
};

/// [`interleave3`] with AVX-512 permutes, 16 lanes at a time: each 16-float output
/// vector takes its R and G lanes by one two-source permute and its B lanes by one
/// masked permute ([`AVX512_INTERLEAVE`]).
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx512f")]
#[inline]
unsafe fn interleave3_avx512(planar: &[[f32; LANES]; 3], flat: &mut [f32]) {
    use std::arch::x86_64::*;
    let idx = AVX512_INTERLEAVE.map(|(rg, b, mask)| {
        (
            _mm512_loadu_si512(rg.as_ptr().cast()),
            _mm512_loadu_si512(b.as_ptr().cast()),
            mask,
        )
    });
    for half in 0..LANES / 16 {
        let r = _mm512_loadu_ps(planar[0].as_ptr().add(16 * half));
        let g = _mm512_loadu_ps(planar[1].as_ptr().add(16 * half));
        let b = _mm512_loadu_ps(planar[2].as_ptr().add(16 * half));
        for (k, &(rg, bi, mask)) in idx.iter().enumerate() {
            let t = _mm512_permutex2var_ps(r, rg, g);
            let v = _mm512_mask_permutexvar_ps(t, mask, bi, b);
            _mm512_storeu_ps(flat.as_mut_ptr().add(48 * half + 16 * k), v);
        }
    }
}

#[cfg(test)]
mod override_tests {
    use super::*;

    /// Names parse back to their paths; unknown names and paths this CPU lacks are
    /// refused naming the value and the paths this CPU has.
    #[test]
    fn names_parse_and_bad_ones_name_the_paths_this_cpu_has() {
        for &p in SimdPath::ALL {
            assert_eq!(SimdPath::from_name(p.name()), Some(p));
            match SimdPath::parse(p.name()) {
                Ok(q) => assert!(q == p && p.is_available()),
                Err(e) => {
                    assert!(!p.is_available());
                    assert!(matches!(e, SimdError::Unavailable { .. }), "{e}");
                }
            }
        }
        let have = available_names();
        assert!(!have.is_empty());
        for bad in ["avx3", "AVX2", " sse2", "", "sse2,avx2+fma"] {
            let e = SimdPath::parse(bad).unwrap_err().to_string();
            assert!(e.starts_with(&format!("'{bad}' is not the name")), "{e}");
            assert!(e.ends_with(&format!("this CPU has {have}")), "{e}");
        }
    }
}
