//! The mutator: byte-level edits (flip, insert, delete, duplicate), the target's dictionary
//! (keys, tags, telling values), numbers replaced by edge cases, lines swapped or dropped, and
//! splices of two corpus inputs — deterministic from a seed.

/// SplitMix64 (Steele, Lea & Flood, OOPSLA 2014, doi:10.1145/2660193.2660195): small, fast,
/// and the same stream on every platform, which is all a fuzzer's choices need.
pub(crate) struct Rng(u64);

impl Rng {
    pub fn new(seed: u64) -> Self {
        Self(seed)
    }

    pub fn next(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        z ^ (z >> 31)
    }

    /// Uniform in `0..n` (`n ≥ 1`).
    pub fn below(&mut self, n: usize) -> usize {
        (self.next() % n as u64) as usize
    }
}

/// Numbers that find edge cases, put where a number was.
const NUMBERS: &[&str] = &[
    "0",
    "-0.0",
    "1",
    "-1",
    "2",
    "1e-300",
    "1e300",
    "1e308",
    "1e999",
    "-1e999",
    "nan",
    "inf",
    "-inf",
    "4294967296",
    "9223372036854775807",
    "18446744073709551616",
    "1000000",
    "100000000",
    "0.5",
    "3.14159",
];

/// Longest input the mutator makes (bytes): the properties are about readers, not size caps.
pub(crate) const MAX_LEN: usize = 64 * 1024;

/// `input` changed by one to four edits; `other` is a second corpus input to splice with.
pub(crate) fn mutate(rng: &mut Rng, input: &[u8], other: &[u8], dict: &[&str]) -> Vec<u8> {
    let mut out = input.to_vec();
    for _ in 0..1 + rng.below(4) {
        edit(rng, &mut out, other, dict);
    }
    out.truncate(MAX_LEN);
    out
}

fn edit(rng: &mut Rng, out: &mut Vec<u8>, other: &[u8], dict: &[&str]) {
    let at = |rng: &mut Rng, v: &Vec<u8>| rng.below(v.len() + 1);
    match rng.below(10) {
        0 if !out.is_empty() => {
            let i = rng.below(out.len());
            out[i] ^= 1 << rng.below(8);
        }
        1 => {
            let i = at(rng, out);
            out.insert(i, rng.next() as u8);
        }
        2 if !out.is_empty() => {
            let i = rng.below(out.len());
            let n = 1 + rng.below(16.min(out.len() - i));
            out.drain(i..i + n);
        }
        3 if !out.is_empty() => {
            let i = rng.below(out.len());
            let n = 1 + rng.below(64.min(out.len() - i));
            let chunk = out[i..i + n].to_vec();
            let j = at(rng, out);
            out.splice(j..j, chunk);
        }
        4 | 5 if !dict.is_empty() => {
            let token = dict[rng.below(dict.len())].as_bytes();
            let i = at(rng, out);
            out.splice(i..i, token.iter().copied());
        }
        6 => replace_number(rng, out),
        7 => edit_lines(rng, out),
        8 if !other.is_empty() => {
            // Splice: a prefix of this input and a suffix of the other.
            let i = at(rng, out);
            let j = rng.below(other.len());
            out.truncate(i);
            out.extend_from_slice(&other[j..]);
        }
        _ => {
            let token = NUMBERS[rng.below(NUMBERS.len())].as_bytes();
            let i = at(rng, out);
            out.splice(i..i, token.iter().copied());
        }
    }
}

/// A run of digits (with its sign, point and exponent) replaced by an edge-case number.
fn replace_number(rng: &mut Rng, out: &mut Vec<u8>) {
    let numeric = |b: u8| b.is_ascii_digit() || b == b'.' || b == b'-' || b == b'e';
    let starts: Vec<usize> = (0..out.len())
        .filter(|&i| out[i].is_ascii_digit() && (i == 0 || !numeric(out[i - 1])))
        .collect();
    if starts.is_empty() {
        return;
    }
    let mut i = starts[rng.below(starts.len())];
    if i > 0 && out[i - 1] == b'-' {
        i -= 1;
    }
    let mut j = i + 1;
    while j < out.len() && numeric(out[j]) {
        j += 1;
    }
    let token = NUMBERS[rng.below(NUMBERS.len())].as_bytes();
    out.splice(i..j, token.iter().copied());
}

/// A line dropped, duplicated or moved.
fn edit_lines(rng: &mut Rng, out: &mut Vec<u8>) {
    let mut lines: Vec<Vec<u8>> = out.split(|&b| b == b'\n').map(<[u8]>::to_vec).collect();
    let i = rng.below(lines.len());
    match rng.below(3) {
        0 => {
            lines.remove(i);
        }
        1 => {
            let line = lines[i].clone();
            lines.insert(rng.below(lines.len() + 1), line);
        }
        _ => {
            let line = lines.remove(i);
            lines.insert(rng.below(lines.len() + 1), line);
        }
    }
    *out = lines.join(&b'\n');
}
