//! The distributions in long form: a stored distribution (JSON, one per job, sample and kind)
//! becomes one row per entry. An entry that is a list of numbers gives `x`, `y`, `z`, `w` in
//! its order (`mass` [m, N_m], `partial_clusters` [layer, m, r_g, starts], ...); an entry that
//! is a number, as in `coordination` [N_0, N_1, ...], gives its position as `x` and itself as
//! `y`.

use super::ExportError;
use crate::store::Value;

/// An entry's four numbers.
type Entry = [Option<f64>; 4];

/// Spreads stored distributions into rows, counting them.
#[derive(Default)]
pub(super) struct Spread {
    pub count: u64,
    /// The entries of the distribution at hand (kept to be refilled, not reallocated).
    entries: Vec<Entry>,
    /// Their x, y, z, w, entry after entry.
    tails: Vec<Value<'static>>,
}

fn real(x: Option<f64>) -> Value<'static> {
    x.map_or(Value::Null, Value::Real)
}

impl Spread {
    /// `stored`: job_id, idx, t, kind, data (the store's distribution row); `each` gets the
    /// rows' shared head job_id, idx, t, kind, and their x, y, z, w, entry after entry.
    pub(super) fn rows(
        &mut self,
        stored: &[Value<'_>],
        mut each: impl FnMut(&[Value<'_>], &[Value<'_>]) -> Result<(), ExportError>,
    ) -> Result<(), ExportError> {
        let &[job, idx, t, kind, Value::Text(data)] = stored else {
            unreachable!("a stored distribution is job_id, idx, t, kind, data");
        };
        self.entries.clear();
        if parse_fast(data, &mut self.entries).is_none() {
            self.entries.clear();
            parse_json(data, &mut self.entries).map_err(|detail| ExportError::Distribution {
                job_id: text(job),
                idx: match idx {
                    Value::Integer(i) => i,
                    _ => -1,
                },
                kind: text(kind),
                detail,
            })?;
        }
        self.tails.clear();
        for xyzw in &self.entries {
            self.tails.extend(xyzw.map(real));
        }
        if !self.entries.is_empty() {
            each(&[job, idx, t, kind], &self.tails)?;
        }
        self.count += self.entries.len() as u64;
        Ok(())
    }
}

/// The entries of a distribution, by serde_json: a list of lists of numbers (the usual shape),
/// else a list of numbers. Names what is wrong with one that is neither.
fn parse_json(data: &str, out: &mut Vec<Entry>) -> Result<(), String> {
    match serde_json::from_str::<Vec<Vec<Option<f64>>>>(data) {
        Ok(rows) => {
            for (k, v) in rows.into_iter().enumerate() {
                if v.is_empty() || v.len() > 4 || v[0].is_none() {
                    return Err(format!(
                        "entry {k} has {} values (1 to 4 expected, the first a number)",
                        v.len()
                    ));
                }
                let mut e = [None; 4];
                e[..v.len()].copy_from_slice(&v);
                out.push(e);
            }
            Ok(())
        }
        Err(e) => match serde_json::from_str::<Vec<f64>>(data) {
            Ok(values) => {
                out.extend(
                    values
                        .into_iter()
                        .enumerate()
                        .map(|(k, v)| [Some(k as f64), Some(v), None, None]),
                );
                Ok(())
            }
            Err(_) => Err(format!("not a list of entries: {e}")),
        },
    }
}

/// The entries of a distribution in the shapes the store writes, read without building JSON
/// values: `[[n, ...], ...]` of 1 to 4 numbers or nulls each (the first a number), or
/// `[n, ...]`, with JSON's whitespace and number syntax. `None` for anything else, which
/// [`parse_json`] then reads or names. Each number is read by `f64::from_str`, which rounds
/// correctly, as serde_json's `float_roundtrip` does, or, an integer of at most 15 digits,
/// summed digit by digit to the same value.
fn parse_fast(data: &str, out: &mut Vec<Entry>) -> Option<()> {
    let mut p = Cursor {
        s: data.as_bytes(),
        at: 0,
    };
    p.expect(b'[')?;
    if p.eat(b']') {
        return p.end();
    }
    if p.peek()? == b'[' {
        loop {
            p.expect(b'[')?;
            let mut e = [None; 4];
            let mut n = 0;
            loop {
                if n == 4 {
                    return None;
                }
                e[n] = p.number_or_null()?;
                n += 1;
                if p.eat(b']') {
                    break;
                }
                p.expect(b',')?;
            }
            e[0]?;
            out.push(e);
            if p.eat(b']') {
                return p.end();
            }
            p.expect(b',')?;
        }
    } else {
        let mut k = 0usize;
        loop {
            let v = p.number()?;
            out.push([Some(k as f64), Some(v), None, None]);
            k += 1;
            if p.eat(b']') {
                return p.end();
            }
            p.expect(b',')?;
        }
    }
}

struct Cursor<'a> {
    s: &'a [u8],
    at: usize,
}

impl Cursor<'_> {
    fn skip_ws(&mut self) {
        while let Some(b' ' | b'\n' | b'\r' | b'\t') = self.s.get(self.at) {
            self.at += 1;
        }
    }

    fn peek(&mut self) -> Option<u8> {
        self.skip_ws();
        self.s.get(self.at).copied()
    }

    fn eat(&mut self, c: u8) -> bool {
        if self.peek() == Some(c) {
            self.at += 1;
            true
        } else {
            false
        }
    }

    fn expect(&mut self, c: u8) -> Option<()> {
        self.eat(c).then_some(())
    }

    fn end(&mut self) -> Option<()> {
        self.skip_ws();
        (self.at == self.s.len()).then_some(())
    }

    fn digits(&mut self) -> usize {
        let from = self.at;
        while self.s.get(self.at).is_some_and(u8::is_ascii_digit) {
            self.at += 1;
        }
        self.at - from
    }

    /// A JSON number: `-`? (`0` | [1-9][0-9]*) (`.` [0-9]+)? ([eE] [+-]? [0-9]+)?
    fn number(&mut self) -> Option<f64> {
        self.skip_ws();
        let from = self.at;
        let negative = self.s.get(self.at) == Some(&b'-');
        if negative {
            self.at += 1;
        }
        let whole = self.at;
        match self.s.get(self.at)? {
            b'0' => self.at += 1,
            b'1'..=b'9' => {
                self.digits();
            }
            _ => return None,
        }
        if !matches!(self.s.get(self.at), Some(b'.' | b'e' | b'E')) && self.at - whole <= 15 {
            // An integer below 10^15 < 2^53 is exact in f64: summed digit by digit, it is the
            // value `f64::from_str` gives (and `-0` is -0.0, as there).
            let n = self.s[whole..self.at]
                .iter()
                .fold(0u64, |n, d| n * 10 + u64::from(d - b'0'));
            let v = n as f64;
            return Some(if negative { -v } else { v });
        }
        if self.s.get(self.at) == Some(&b'.') {
            self.at += 1;
            if self.digits() == 0 {
                return None;
            }
        }
        if let Some(b'e' | b'E') = self.s.get(self.at) {
            self.at += 1;
            if let Some(b'+' | b'-') = self.s.get(self.at) {
                self.at += 1;
            }
            if self.digits() == 0 {
                return None;
            }
        }
        // The bytes are ASCII, checked above.
        let text = std::str::from_utf8(&self.s[from..self.at]).ok()?;
        let v: f64 = text.parse().ok()?;
        // serde_json refuses a number out of f64's range; so does this path.
        v.is_finite().then_some(v)
    }

    fn number_or_null(&mut self) -> Option<Option<f64>> {
        if self.peek()? == b'n' {
            if self.s[self.at..].starts_with(b"null") {
                self.at += 4;
                return Some(None);
            }
            return None;
        }
        self.number().map(Some)
    }
}

fn text(v: Value<'_>) -> String {
    match v {
        Value::Text(s) => s.to_string(),
        other => format!("{other:?}"),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The fast reader gives what serde_json gives, to the bit, on every shape it takes, and
    /// takes nothing serde_json would refuse.
    #[test]
    fn the_fast_reader_agrees_with_serde_json() {
        let cases = [
            "[]",
            " [ ] ",
            "[[1,2]]",
            "[[1,2.5],[2,1e3],[3,-0.0]]",
            "[[1,null,3,4]]",
            "[[ 1 , 2 ] , [ 3 ,\n4 ]]",
            "[40,30,20,8,2]",
            "[0.1,0.30000000000000004,1.7976931348623157e308,5e-324,-0]",
            "[[1,2.2250738585072014e-308,3.0000000000000004]]",
            "[[123456789012345678901234567890,1E+2,1e-2]]",
            "[[1.0,2.0,0.1],[2.0,2.05,0.08]]",
            "[18446744073709551617,9007199254740993]",
            "[999999999999999,1000000000000001,-999999999999999,-0,0,-7]",
            "[[12,345],[-6789,0]]",
        ];
        for c in cases {
            let mut fast = vec![];
            let mut json = vec![];
            assert!(parse_fast(c, &mut fast).is_some(), "{c}");
            parse_json(c, &mut json).unwrap();
            let bits = |v: &[Entry]| -> Vec<[Option<u64>; 4]> {
                v.iter().map(|e| e.map(|x| x.map(f64::to_bits))).collect()
            };
            assert_eq!(bits(&fast), bits(&json), "{c}");
        }
        for bad in [
            "",
            "[",
            "[[]]",
            "[[1,2,3,4,5]]",
            "[[null,1]]",
            "{\"m\":1}",
            "[1,]",
            "[01]",
            "[1.]",
            "[.5]",
            "[+1]",
            "[1e]",
            "[nul]",
            "[[1],2]",
            "[1,[2]]",
            "[1] x",
            "[1e400]",
            "[NaN]",
            "[\"1\"]",
        ] {
            let mut fast = vec![];
            assert!(parse_fast(bad, &mut fast).is_none(), "{bad}");
            let mut json = vec![];
            assert!(parse_json(bad, &mut json).is_err(), "{bad}");
        }
    }
}
