//! How the files write numbers: the standard formatter's text, made without its
//! general machinery where the files write many (STEP's coordinates, the run CSVs'
//! samples, the plots' paths).
//!
//! - [`NineDecimals`]: `format!("{x:.9}")` with the trailing zeros dropped (one kept after
//!   the point), zero below 10⁻¹²; the decimal made exactly from the double's bits.
//! - [`push_shortest`]: `format!("{x}")`, the shortest text that reads back as `x`, from
//!   the `zmij` crate's shortest digits (already built for serde_json), laid out as the
//!   standard formatter lays them out; [`push_shortest_f32`] the same of an f32 (the svg
//!   crate's path numbers, [`crate::plot::PathText`]).
//!
//! Each is tested against the standard formatter on hundreds of thousands of numbers.

use std::fmt::Write as _;

/// Appends `format!("{x}")` to `out`: the shortest decimal that reads back as `x`, never
/// in exponent form. `zmij` gives the same shortest digits but in two cases, which are
/// left to the standard formatter: outside 10⁻⁵…10¹⁶ it writes an exponent; and where `x`
/// lies exactly halfway between the two shortest decimals of f places it takes the even
/// one, where the standard formatter takes the one further from zero. Such an `x` is
/// (2d + 1)·10⁻ᶠ/2 = (2d + 1)/5ᶠ · 2⁻ᶠ⁻¹, an odd integer times 2⁻ᶠ⁻¹ (a double is a
/// dyadic fraction): its lowest set bit is worth 2⁻ᶠ⁻¹. Only those go to the standard
/// formatter (among the rook's 23,400 samples, none). Its 1.0 is the standard
/// formatter's 1.
pub fn push_shortest(out: &mut String, x: f64) {
    let mut buf = zmij::Buffer::new();
    let s = if x.is_finite() { buf.format_finite(x) } else { "e" };
    // x = m · 2^(biased − 1075), m with its leading bit (a normal x).
    let bits = x.to_bits();
    let biased = ((bits >> 52) & 0x7ff) as i64;
    let m = (bits & ((1u64 << 52) - 1)) | (1u64 << 52);
    lay_out(out, s, biased - 1075 + i64::from(m.trailing_zeros()), |o| {
        let _ = write!(o, "{x}");
    });
}

/// [`push_shortest`] of an f32 (`format!("{x}")` of it): the svg crate keeps a path's
/// numbers as f32 and writes them so.
pub fn push_shortest_f32(out: &mut String, x: f32) {
    let mut buf = zmij::Buffer::new();
    let s = if x.is_finite() { buf.format_finite(x) } else { "e" };
    // x = m · 2^(biased − 150), m with its leading bit (a normal x).
    let bits = x.to_bits();
    let biased = i64::from((bits >> 23) & 0xff);
    let m = (bits & ((1u32 << 23) - 1)) | (1u32 << 23);
    lay_out(out, s, biased - 150 + i64::from(m.trailing_zeros()), |o| {
        let _ = write!(o, "{x}");
    });
}

/// `zmij`'s text `s` of a number whose lowest set bit is worth 2^`lowest_bit`, as the
/// standard formatter writes it, or `standard` where they differ (see [`push_shortest`]).
fn lay_out(out: &mut String, s: &str, lowest_bit: i64, standard: impl FnOnce(&mut String)) {
    let places = s.find('.').map_or(0, |dot| s.len() - dot - 1) as i64;
    let halfway = !s.ends_with(".0") && lowest_bit == -places - 1;
    if s.contains('e') || halfway {
        standard(out);
    } else {
        out.push_str(s.strip_suffix(".0").unwrap_or(s));
    }
}

/// A number to nine decimals (STEP's lengths and directions), the trailing zeros dropped
/// (one kept after the point), and zero for |x| < 10⁻¹². The same text as
/// `format!("{x:.9}")` so trimmed: the decimal is made exactly from the double's bits,
/// rounded half to even as the standard formatter rounds.
pub struct NineDecimals(pub f64);

impl std::fmt::Display for NineDecimals {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let v = if self.0.abs() < 1e-12 { 0.0 } else { self.0 };
        let mut buf = [0u8; 48];
        match nine_decimals(v, &mut buf) {
            Some(text) => f.write_str(text),
            None => {
                let s = format!("{v:.9}");
                let s = s.trim_end_matches('0');
                if s.ends_with('.') { write!(f, "{s}0") } else { f.write_str(s) }
            }
        }
    }
}

/// `v` to nine decimals, trimmed as [`NineDecimals`] writes it, into `buf`; `None` where
/// the exact product v·10⁹ does not fit the integer arithmetic: a non-finite `v`, |v| ≥
/// 2³⁰, or |v| < 2⁻⁷⁴ (a shift of 127 bits or more; [`NineDecimals`] writes those as
/// zero before it asks).
fn nine_decimals(v: f64, buf: &mut [u8; 48]) -> Option<&str> {
    const SCALE: u128 = 1_000_000_000;
    if !v.is_finite() || v.abs() >= (1u64 << 30) as f64 {
        return None;
    }
    let bits = v.to_bits();
    let negative = bits >> 63 == 1;
    let (biased, fraction) = (((bits >> 52) & 0x7ff) as i32, bits & ((1u64 << 52) - 1));
    // v = m · 2^e exactly.
    let (m, e) = if biased == 0 { (fraction, -1074) } else { (fraction | (1u64 << 52), biased - 1075) };
    // N = v · 10⁹ rounded half to even, exactly: m · 10⁹ < 2⁸³, shifted right by k = −e
    // bits (e ≤ −23 below 2³⁰).
    let product = m as u128 * SCALE;
    let n = if m == 0 {
        0
    } else {
        let k = (-e) as u32;
        if k >= 127 {
            return None;
        }
        let (q, r, half) = (product >> k, product & ((1u128 << k) - 1), 1u128 << (k - 1));
        if r > half || (r == half && q & 1 == 1) { q + 1 } else { q }
    };
    let (whole, mut frac) = ((n / SCALE) as u64, (n % SCALE) as u32);
    let mut at = 0;
    if negative {
        buf[0] = b'-';
        at = 1;
    }
    // The whole part, then the point and the fraction's nine digits less its trailing zeros.
    let mut digits = [0u8; 20];
    let (mut w, mut len) = (whole, 0);
    loop {
        digits[len] = b'0' + (w % 10) as u8;
        len += 1;
        w /= 10;
        if w == 0 {
            break;
        }
    }
    for d in digits[..len].iter().rev() {
        buf[at] = *d;
        at += 1;
    }
    buf[at] = b'.';
    at += 1;
    let mut places = 9;
    while places > 1 && frac % 10 == 0 {
        frac /= 10;
        places -= 1;
    }
    for i in (0..places).rev() {
        buf[at + i] = b'0' + (frac % 10) as u8;
        frac /= 10;
    }
    at += places;
    std::str::from_utf8(&buf[..at]).ok()
}

#[cfg(test)]
mod tests {
    use super::NineDecimals as Num;

    /// The standard formatter's nine decimals, trimmed as the file writes them: the text
    /// [`Num`] must make from the bits alone.
    fn by_formatter(x: f64) -> String {
        let v = if x.abs() < 1e-12 { 0.0 } else { x };
        let s = format!("{v:.9}");
        let s = s.trim_end_matches('0');
        if s.ends_with('.') { format!("{s}0") } else { s.to_string() }
    }

    /// The project's seeded generator ([`crate::study::SplitMix64`]) as a closure: the
    /// tests' numbers, the same every run.
    fn generator(seed: u64) -> impl FnMut() -> u64 {
        let mut rng = crate::study::SplitMix64(seed);
        move || rng.next_u64()
    }

    #[test]
    fn the_numbers_are_the_standard_formatters_nine_decimals() {
        // Doubles of every exponent the files meet (10⁻¹³ to 10⁹ mm), random mantissas
        // (a fixed seed), both signs; odd k/2^j for j ≥ 10, among them the exact
        // ties of the tenth decimal (1/1024 = 0.0009765625 writes 0.000976562: half to
        // even); and the edges: zero, 10⁻¹², 2³⁰ and beyond, the non-finite.
        let mut next = generator(0x2545_f491_4f6c_dd1d);
        let mut values = vec![0.0, -0.0, 1e-12, -1e-12, 0.999_999_999_5, 1.0, (1u64 << 30) as f64, 1e300];
        values.extend([f64::NAN, f64::INFINITY, f64::NEG_INFINITY, f64::MIN_POSITIVE, 5e-324]);
        for _ in 0..200_000 {
            let r = next();
            let exponent = (r % 75) as i32 - 43;
            let mantissa = 1.0 + (next() >> 12) as f64 / (1u64 << 52) as f64;
            let sign = if r & (1 << 40) == 0 { 1.0 } else { -1.0 };
            values.push(sign * mantissa * 2f64.powi(exponent));
        }
        for j in 10..40 {
            for _ in 0..200 {
                let k = (next() % (1 << 20)) | 1;
                values.push(k as f64 / 2f64.powi(j));
            }
        }
        for v in values {
            assert_eq!(Num(v).to_string(), by_formatter(v), "{v:e}");
        }
    }

    #[test]
    fn the_shortest_text_is_the_standard_formatters() {
        // Random bit patterns of every finite double (exponent form and all), and random
        // doubles of the magnitudes the files write (10⁻⁸ to 10⁸), both signs, with the
        // integers, the halves and the edges.
        let mut next = generator(0x9e37_79b9_7f4a_7c15);
        let mut values = vec![0.0, -0.0, 1.0, -1.0, 0.5, 1e-5, 9.999e-6, 1e16, 9.999e15, 1e300, 5e-324];
        // Exact ties of the shortest digits (the standard formatter writes …796.13).
        values.extend((0..2000).map(|i| 233115890514796.0 + 0.125 + 7.0 * i as f64));
        values.extend((0..2000).map(|i| 1097718834198879.0 + 0.25 + 4.0 * i as f64));
        values.extend([f64::NAN, f64::INFINITY, f64::NEG_INFINITY, f64::MAX, f64::MIN_POSITIVE]);
        for i in 0..300_000 {
            let bits = next();
            let v = f64::from_bits(bits);
            if v.is_finite() {
                values.push(v);
            }
            let exponent = (next() % 54) as i32 - 27;
            let mantissa = 1.0 + (next() >> 12) as f64 / (1u64 << 52) as f64;
            values.push(if i % 2 == 0 { 1.0 } else { -1.0 } * mantissa * 2f64.powi(exponent));
            values.push((next() % 100_000) as f64 / 2f64.powi(i % 12));
        }
        for v in values {
            let mut s = String::new();
            super::push_shortest(&mut s, v);
            assert_eq!(s, format!("{v}"), "{v:e}");
        }
    }

    #[test]
    fn the_shortest_text_of_an_f32_is_the_standard_formatters() {
        // As for f64: random bit patterns of every finite f32, random f32 of the
        // magnitudes the drawings write (2⁻¹⁵ to 2¹⁴, both signs), dyadic fractions, and
        // exact halfway cases of the shortest digits (the formatter writes …0.13 where
        // `zmij` writes …0.12; found among the dyadics).
        let mut next = generator(0x853c_49e6_748f_ea9b);
        let mut values: Vec<f32> = vec![0.0, -0.0, 1.0, -1.0, 0.5, 1e-5, 1e9, f32::MAX, f32::MIN_POSITIVE];
        values.extend([f32::NAN, f32::INFINITY, f32::NEG_INFINITY, 1e-45]);
        for i in 0..300_000 {
            let v = f32::from_bits(next() as u32);
            if v.is_finite() {
                values.push(v);
            }
            let exponent = (next() % 30) as i32 - 15;
            let mantissa = 1.0 + (next() >> 41) as f32 / (1u32 << 23) as f32;
            values.push(if i % 2 == 0 { 1.0 } else { -1.0 } * mantissa * 2f32.powi(exponent));
            values.push((next() % 100_000) as f32 / 2f32.powi(i % 12));
        }
        let mut halfway = 0;
        for v in values {
            let mut s = String::new();
            super::push_shortest_f32(&mut s, v);
            assert_eq!(s, format!("{v}"), "{v:e}");
            let mut z = zmij::Buffer::new();
            if v.is_finite()
                && !z.format_finite(v).contains('e')
                && z.format_finite(v).trim_end_matches(".0") != s
            {
                halfway += 1;
            }
        }
        // The halfway cases are among them, so the test meets the case it guards.
        assert!(halfway > 0);
    }
}
