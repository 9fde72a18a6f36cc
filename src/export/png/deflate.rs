//! A small, fast deflate encoder (RFC 1951) for filtered PNG rows, written so that
//! independent pieces of one image can be compressed on all cores and concatenated
//! into one valid zlib stream (RFC 1950), as `pigz` does for gzip.
//!
//! Each piece is one dynamic-Huffman block (RFC 1951 §3.2.7) of literals and matches at
//! distances 1 (runs of a byte) and 3 (a pixel's three residuals repeated), found by
//! comparing 8 bytes at a time, with code lengths from the piece's own symbol counts
//! (Huffman's algorithm, limited to 15 bits by moving codes between lengths until the
//! Kraft sum is exactly 1, so every code is complete as zlib requires). A piece never
//! refers to bytes before its start, and every piece but the last ends with an empty
//! stored block (a "sync flush", §3.2.4), so the next starts on a byte boundary at a
//! block header: the pieces concatenate into one deflate stream.

/// Largest match length (RFC 1951 §3.2.5).
const MAX_MATCH: usize = 258;
/// Shortest match worth coding.
const MIN_MATCH: usize = 3;
/// Number of literal/length symbols (0–255 literals, 256 end of block, 257–285 lengths).
const LITLEN_SYMBOLS: usize = 286;
/// End-of-block symbol.
const END_OF_BLOCK: usize = 256;
/// Longest literal/length and distance code (RFC 1951 §3.2.7).
const MAX_CODE_BITS: u8 = 15;
/// Longest code-length code.
const MAX_CL_BITS: u8 = 7;
/// The order in which code-length code lengths are sent (RFC 1951 §3.2.7).
const CL_ORDER: [usize; 19] = [
    16, 17, 18, 0, 8, 7, 9, 6, 10, 5, 11, 4, 12, 3, 13, 2, 14, 1, 15,
];
/// Distance codes used: code 0 is distance 1, code 2 is distance 3 (RFC 1951 §3.2.5);
/// both get one bit, a complete code.
const DIST_LENGTHS: [u8; 3] = [1, 0, 1];

/// Token encoding in the scratch buffer: literals 0–255, then matches.
const MATCH_D1: u16 = 256;
const MATCH_D3: u16 = 512;

/// The length symbol (257–285) and its extra bits for a match length 3–258
/// (RFC 1951 §3.2.5).
fn length_symbol(len: usize) -> (usize, u32, u32) {
    const BASE: [u16; 29] = [
        3, 4, 5, 6, 7, 8, 9, 10, 11, 13, 15, 17, 19, 23, 27, 31, 35, 43, 51, 59, 67, 83, 99, 115,
        131, 163, 195, 227, 258,
    ];
    const EXTRA: [u8; 29] = [
        0, 0, 0, 0, 0, 0, 0, 0, 1, 1, 1, 1, 2, 2, 2, 2, 3, 3, 3, 3, 4, 4, 4, 4, 5, 5, 5, 5, 0,
    ];
    let i = BASE.partition_point(|&b| b as usize <= len) - 1;
    (257 + i, EXTRA[i] as u32, (len - BASE[i] as usize) as u32)
}

/// Writes bits least significant first (RFC 1951 §3.1.1).
struct BitWriter<'a> {
    out: &'a mut Vec<u8>,
    acc: u64,
    bits: u32,
}

impl BitWriter<'_> {
    /// Appends the low `n` (≤ 32) bits of `value`.
    #[inline(always)]
    fn put(&mut self, value: u32, n: u32) {
        self.acc |= (value as u64) << self.bits;
        self.bits += n;
        if self.bits >= 32 {
            self.out.extend_from_slice(&(self.acc as u32).to_le_bytes());
            self.acc >>= 32;
            self.bits -= 32;
        }
    }

    /// Pads with zero bits to a byte boundary and writes out what is pending.
    fn align(&mut self) {
        while self.bits > 0 {
            self.out.push(self.acc as u8);
            self.acc >>= 8;
            self.bits = self.bits.saturating_sub(8);
        }
        self.acc = 0;
    }
}

/// Huffman code lengths for `freq` (0 for unused symbols), at most `max_bits` long,
/// forming a complete code: Σ 2^−len = 1. At least two symbols get a code (a used
/// symbol is paired with symbol 0 or 1 when it is alone).
pub(super) fn code_lengths(freq: &[u32], max_bits: u8) -> Vec<u8> {
    let mut used: Vec<(u32, usize)> = freq
        .iter()
        .enumerate()
        .filter(|(_, &f)| f > 0)
        .map(|(s, &f)| (f, s))
        .collect();
    while used.len() < 2 {
        let spare = (0..freq.len())
            .find(|s| !used.iter().any(|&(_, u)| u == *s))
            .expect("an alphabet of at least two symbols");
        used.push((1, spare));
    }
    used.sort_unstable();
    let n = used.len();
    // Huffman's algorithm with two queues: leaves in order of weight, and internal
    // nodes, which are created in order of weight.
    let mut weight: Vec<u64> = used.iter().map(|&(f, _)| f as u64).collect();
    let mut parent = vec![0usize; 2 * n - 1];
    let (mut leaf, mut inner) = (0usize, n);
    let mut take = |weight: &Vec<u64>, next: usize| -> usize {
        if leaf < n && (inner >= next || weight[leaf] <= weight[inner]) {
            leaf += 1;
            leaf - 1
        } else {
            inner += 1;
            inner - 1
        }
    };
    for next in n..2 * n - 1 {
        let a = take(&weight, next);
        let b = take(&weight, next);
        weight.push(weight[a] + weight[b]);
        parent[a] = next;
        parent[b] = next;
    }
    // Depths, from the root (the last node) down.
    let mut depth = vec![0u32; 2 * n - 1];
    for node in (0..2 * n - 2).rev() {
        depth[node] = depth[parent[node]] + 1;
    }
    // Count codes per length, folding lengths beyond the limit into it, then move codes
    // until the Kraft sum is exact: each step removes one code of the longest length
    // and splits a shorter code into two one bit longer (the count stays, the sum
    // drops by one unit of 2^−max).
    let max = max_bits as usize;
    let mut count = vec![0u32; max + 1];
    for &d in &depth[..n] {
        count[(d as usize).min(max)] += 1;
    }
    let mut kraft: u64 = (1..=max).map(|l| (count[l] as u64) << (max - l)).sum();
    while kraft > 1 << max {
        count[max] -= 1;
        let l = (1..max)
            .rev()
            .find(|&l| count[l] > 0)
            .expect("a shorter code");
        count[l] -= 1;
        count[l + 1] += 2;
        kraft -= 1;
    }
    // The most frequent symbols get the shortest codes.
    let mut lengths = vec![0u8; freq.len()];
    let mut by_weight = used.iter().rev();
    for (l, &c) in count.iter().enumerate().skip(1) {
        for _ in 0..c {
            let &(_, s) = by_weight.next().expect("one length per symbol");
            lengths[s] = l as u8;
        }
    }
    lengths
}

/// Canonical codes for `lengths` (RFC 1951 §3.2.2), bit-reversed for LSB-first output.
fn canonical_codes(lengths: &[u8]) -> Vec<u32> {
    let mut count = [0u32; 16];
    for &l in lengths {
        count[l as usize] += 1;
    }
    count[0] = 0;
    let mut next = [0u32; 16];
    let mut code = 0u32;
    for bits in 1..16 {
        code = (code + count[bits - 1]) << 1;
        next[bits] = code;
    }
    lengths
        .iter()
        .map(|&l| {
            if l == 0 {
                return 0;
            }
            let c = next[l as usize];
            next[l as usize] += 1;
            c.reverse_bits() >> (32 - l as u32)
        })
        .collect()
}

/// Length of the match at `i` against the bytes `dist` back, at most `limit`.
#[inline(always)]
fn match_len(data: &[u8], i: usize, dist: usize, limit: usize) -> usize {
    let mut m = 0;
    while m + 8 <= limit {
        let a = u64::from_le_bytes(data[i + m..i + m + 8].try_into().expect("8 bytes"));
        let b = u64::from_le_bytes(
            data[i + m - dist..i + m - dist + 8]
                .try_into()
                .expect("8 bytes"),
        );
        let x = a ^ b;
        if x != 0 {
            return m + (x.trailing_zeros() / 8) as usize;
        }
        m += 8;
    }
    while m < limit && data[i + m] == data[i + m - dist] {
        m += 1;
    }
    m
}

/// `0x80` in every byte of `v` that is zero, nothing elsewhere (exact, no carries
/// between bytes).
#[inline(always)]
fn zero_bytes(v: u64) -> u64 {
    const LOW7: u64 = 0x7F7F_7F7F_7F7F_7F7F;
    !(((v & LOW7) + LOW7) | v | LOW7)
}

/// Greedy parse of `data` into literals and matches at distance 1 or 3. Eight bytes are
/// compared with the bytes 1 and 3 back at once; where no match of 3 or more starts in
/// the first six, those six are literals.
fn tokenize(data: &[u8], tokens: &mut Vec<u16>) {
    tokens.clear();
    let n = data.len();
    let load = |i: usize| u64::from_le_bytes(data[i..i + 8].try_into().expect("8 bytes"));
    let mut i = 0;
    while i < n {
        if i >= 3 && i + 8 <= n {
            let x = load(i);
            let e3 = zero_bytes(x ^ load(i - 3));
            let e1 = zero_bytes(x ^ load(i - 1));
            // Bytes j (0 ≤ j ≤ 5) where bytes j, j + 1, j + 2 all repeat.
            let starts = (e3 & e3 >> 8 & e3 >> 16 | e1 & e1 >> 8 & e1 >> 16) & 0x8080_8080_8080;
            let literals = if starts == 0 {
                6
            } else {
                (starts.trailing_zeros() / 8) as usize
            };
            tokens.extend(data[i..i + literals].iter().map(|&b| b as u16));
            i += literals;
            if starts == 0 {
                continue;
            }
        }
        let limit = (n - i).min(MAX_MATCH);
        let m3 = if i >= 3 {
            match_len(data, i, 3, limit)
        } else {
            0
        };
        let m1 = if i >= 1 && m3 < limit {
            match_len(data, i, 1, limit)
        } else {
            0
        };
        if m3.max(m1) >= MIN_MATCH {
            if m3 >= m1 {
                tokens.push(MATCH_D3 + (m3 - MIN_MATCH) as u16);
                i += m3;
            } else {
                tokens.push(MATCH_D1 + (m1 - MIN_MATCH) as u16);
                i += m1;
            }
        } else {
            tokens.push(data[i] as u16);
            i += 1;
        }
    }
}

/// Run-length codes of a code-length sequence (RFC 1951 §3.2.7): symbols 0–15 as
/// they are, 16 (repeat the previous 3–6 times), 17 (3–10 zeros), 18 (11–138 zeros),
/// each with its extra-bit value.
fn rle_lengths(lengths: &[u8]) -> Vec<(u8, u8)> {
    let mut out = Vec::new();
    let mut i = 0;
    while i < lengths.len() {
        let v = lengths[i];
        let run = lengths[i..].iter().take_while(|&&x| x == v).count();
        if v == 0 && run >= 3 {
            let r = run.min(138);
            out.push(if r >= 11 {
                (18, (r - 11) as u8)
            } else {
                (17, (r - 3) as u8)
            });
            i += r;
        } else if v != 0 && run >= 4 {
            out.push((v, 0));
            let r = (run - 1).min(6);
            out.push((16, (r - 3) as u8));
            i += 1 + r;
        } else {
            out.push((v, 0));
            i += 1;
        }
    }
    out
}

/// Compresses `data` as one deflate block appended to `out`: final (`BFINAL`) when
/// `last`, else followed by an empty stored block so that the output ends on a byte
/// boundary at a block boundary. `tokens` is scratch space.
pub fn compress_piece(data: &[u8], last: bool, tokens: &mut Vec<u16>, out: &mut Vec<u8>) {
    tokenize(data, tokens);
    // Counts per token value, then per symbol.
    let mut token_freq = [0u32; 768];
    for &t in tokens.iter() {
        token_freq[t as usize] += 1;
    }
    let mut litlen_freq = [0u32; LITLEN_SYMBOLS];
    litlen_freq[END_OF_BLOCK] = 1;
    for (t, &f) in token_freq.iter().enumerate() {
        let sym = if t < 256 {
            t
        } else {
            length_symbol(MIN_MATCH + (t & 255)).0
        };
        litlen_freq[sym] += f;
    }
    let lit_lengths = code_lengths(&litlen_freq, MAX_CODE_BITS);
    let lit_codes = canonical_codes(&lit_lengths);
    let hlit = 257.max(lit_lengths.iter().rposition(|&l| l > 0).unwrap_or(0) + 1);
    let all_lengths: Vec<u8> = lit_lengths[..hlit]
        .iter()
        .chain(&DIST_LENGTHS)
        .copied()
        .collect();
    let rle = rle_lengths(&all_lengths);
    let mut cl_freq = [0u32; 19];
    for &(s, _) in &rle {
        cl_freq[s as usize] += 1;
    }
    let cl_lengths = code_lengths(&cl_freq, MAX_CL_BITS);
    let cl_codes = canonical_codes(&cl_lengths);
    let hclen = 4.max(
        CL_ORDER
            .iter()
            .rposition(|&s| cl_lengths[s] > 0)
            .unwrap_or(0)
            + 1,
    );

    // One table entry per token: the code (and extra bits, and the one-bit distance
    // code) as one bit string.
    let dist_code = canonical_codes(&DIST_LENGTHS);
    let mut table = vec![(0u32, 0u32); 768];
    for (t, entry) in table.iter_mut().enumerate() {
        *entry = if t < 256 {
            (lit_codes[t], lit_lengths[t] as u32)
        } else {
            let (sym, extra_bits, extra) = length_symbol(MIN_MATCH + (t & 255));
            if sym >= lit_lengths.len() || lit_lengths[sym] == 0 {
                continue; // not used in this piece
            }
            let d = if t < MATCH_D3 as usize { 0 } else { 2 };
            let n = lit_lengths[sym] as u32;
            let bits = lit_codes[sym] | extra << n | dist_code[d] << (n + extra_bits);
            (bits, n + extra_bits + DIST_LENGTHS[d] as u32)
        };
    }

    out.reserve(data.len() / 4 + 64);
    let mut w = BitWriter {
        out,
        acc: 0,
        bits: 0,
    };
    w.put(last as u32, 1);
    w.put(2, 2); // dynamic Huffman codes
    w.put((hlit - 257) as u32, 5);
    w.put((DIST_LENGTHS.len() - 1) as u32, 5);
    w.put((hclen - 4) as u32, 4);
    for &s in &CL_ORDER[..hclen] {
        w.put(cl_lengths[s] as u32, 3);
    }
    for &(s, extra) in &rle {
        w.put(cl_codes[s as usize], cl_lengths[s as usize] as u32);
        match s {
            16 => w.put(extra as u32, 2),
            17 => w.put(extra as u32, 3),
            18 => w.put(extra as u32, 7),
            _ => {}
        }
    }
    for &t in tokens.iter() {
        let (bits, n) = table[t as usize];
        w.put(bits, n);
    }
    w.put(lit_codes[END_OF_BLOCK], lit_lengths[END_OF_BLOCK] as u32);
    if !last {
        w.put(0, 3); // an empty stored block: BFINAL 0, BTYPE 00
        w.align();
        w.out.extend_from_slice(&[0, 0, 0xFF, 0xFF]);
    }
    w.align();
}

/// Adler-32 of `a ‖ b` from the checksums of `a` and `b` and the length of `b`
/// (RFC 1950 §8.2: A = 1 + Σ bytes, B = Σ of the running A, both mod 65521).
pub fn adler32_concat(a: u32, b: u32, b_len: usize) -> u32 {
    const M: u64 = 65_521;
    let (a1, b1) = ((a & 0xFFFF) as u64, (a >> 16) as u64);
    let (a2, b2) = ((b & 0xFFFF) as u64, (b >> 16) as u64);
    let sum_a = (a1 + a2 + M - 1) % M;
    let sum_b = (b1 + b2 + (b_len as u64 % M) * ((a1 + M - 1) % M)) % M;
    (sum_b << 16 | sum_a) as u32
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn code_lengths_are_complete_and_limited() {
        // Fibonacci weights force a Huffman tree deeper than 15.
        let mut freq = vec![0u32; 40];
        let (mut a, mut b) = (1u32, 1u32);
        for f in freq.iter_mut().take(30) {
            *f = a;
            (a, b) = (b, a + b);
        }
        for (f, max) in [
            (freq.clone(), 15u8),
            (freq[..19].to_vec(), 7),
            (vec![0, 5], 15),
        ] {
            let l = code_lengths(&f, max);
            let kraft: f64 = l
                .iter()
                .filter(|&&x| x > 0)
                .map(|&x| 0.5f64.powi(x as i32))
                .sum();
            assert_eq!(kraft, 1.0, "lengths {l:?}");
            assert!(l.iter().all(|&x| x <= max), "lengths {l:?} over {max}");
            for (s, &w) in f.iter().enumerate() {
                assert!(w == 0 || l[s] > 0, "symbol {s} used but has no code");
            }
        }
    }

    #[test]
    fn adler_of_a_concatenation() {
        let data: Vec<u8> = (0..100_000u32).map(|i| (i * 31 % 253) as u8).collect();
        let whole = simd_adler32::adler32(&data.as_slice());
        for cut in [0usize, 1, 5551, 5552, 70_000, 100_000] {
            let (a, b) = data.split_at(cut);
            let joined = adler32_concat(
                simd_adler32::adler32(&a),
                simd_adler32::adler32(&b),
                b.len(),
            );
            assert_eq!(joined, whole, "cut at {cut}");
        }
    }
}
