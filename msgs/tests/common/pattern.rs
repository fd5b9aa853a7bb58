//! The fixture value generator of `msgs/tools/make_fixtures.py`, in Rust: a serde
//! `Deserializer` that fills any message struct depth-first in field order, drawing one
//! value per primitive exactly as the Python `Gen` does. Keep the two in step.

use serde::de::value::Error;
use serde::de::{self, DeserializeOwned, DeserializeSeed, SeqAccess, Visitor};

const F64_BITS: [u64; 11] = [
    0x7FF0_0000_0000_0000,
    0xFFF0_0000_0000_0000,
    0x7FF8_0000_0000_0000,
    0x0000_0000_0000_0001,
    0x8000_0000_0000_0000,
    0x7FEF_FFFF_FFFF_FFFF,
    0x8010_0000_0000_0000,
    0x3FD5_5555_5555_5555,
    0xFFF8_0000_0000_0000,
    0x7FF8_0000_0000_0123,
    0x000F_FFFF_FFFF_FFFF,
];
const F32_BITS: [u32; 10] = [
    0x7F80_0000,
    0xFF80_0000,
    0x7FC0_0000,
    0x0000_0001,
    0x8000_0000,
    0x7F7F_FFFF,
    0x8080_0000,
    0x3DCC_CCCD,
    0xFFC0_0000,
    0x7FC0_0123,
];
const I8S: [i8; 5] = [-128, 127, -1, 0, 1];
const U8S: [u8; 5] = [0, 255, 1, 128, 127];
const I16S: [i16; 5] = [-32768, 32767, -1, 0, 1];
const U16S: [u16; 4] = [0, 65535, 1, 32768];
const I32S: [i32; 5] = [i32::MIN, i32::MAX, -1, 0, 1];
const U32S: [u32; 4] = [0, u32::MAX, 1, 1 << 31];
const I64S: [i64; 5] = [i64::MIN, i64::MAX, -1, 0, 1];
const U64S: [u64; 4] = [0, u64::MAX, 1, 1 << 63];
const STRINGS: [&str; 5] = [
    "",
    "ümlaut — 日本語 ✓ 🦀",
    "map",
    "",
    "tab\t newline\n quote\" back\\slash",
];
const LONG_STRING_INDEX: usize = 3; // "x" * 300 in Python
const ALPHABET: [&str; 11] = ["a", "b", "Z", "0", " ", "é", "ß", "日", "🦀", "_", "/"];
const SEQ_LENS: [usize; 4] = [1, 3, 0, 2];
const LONG_LEN: usize = 300;
const LONG_INNER_LEN: usize = 2;

/// The generated cases, as in the Python script.
pub const GENERATED_CASES: [&str; 5] = ["zero", "extreme", "long", "random1", "random2"];

#[derive(Clone, Copy, PartialEq, Eq)]
enum Mode {
    Zero,
    Extreme,
    Long,
    Random,
}

#[derive(Default)]
struct Counters {
    f64: usize,
    f32: usize,
    i8: usize,
    u8: usize,
    i16: usize,
    u16: usize,
    i32: usize,
    u32: usize,
    i64: usize,
    u64: usize,
    bool: usize,
    string: usize,
    seq: usize,
}

fn cycle<T: Copy>(table: &[T], counter: &mut usize) -> T {
    let v = table[*counter % table.len()];
    *counter += 1;
    v
}

/// Generator state; also records the serde field names of every struct it fills.
pub struct Pattern {
    mode: Mode,
    state: u64,
    c: Counters,
    depth: usize,
    /// `(struct name, serde field names)` in the order the structs were entered.
    pub structs: Vec<(&'static str, &'static [&'static str])>,
}

impl Pattern {
    /// A generator for one of [`GENERATED_CASES`].
    pub fn new(case: &str) -> Self {
        let (mode, state) = match case {
            "zero" => (Mode::Zero, 0),
            "extreme" => (Mode::Extreme, 0),
            "long" => (Mode::Long, 0),
            _ => {
                let seed = case.strip_prefix("random").and_then(|s| s.parse().ok());
                (
                    Mode::Random,
                    seed.unwrap_or_else(|| panic!("unknown case {case}")),
                )
            }
        };
        Self {
            mode,
            state,
            c: Counters::default(),
            depth: 0,
            structs: Vec::new(),
        }
    }

    fn u64_raw(&mut self) -> u64 {
        // splitmix64
        self.state = self.state.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.state;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }

    fn unit(&mut self) -> f64 {
        (self.u64_raw() >> 11) as f64 * (1.0 / 9_007_199_254_740_992.0) * 2000.0 - 1000.0
    }

    fn f64(&mut self) -> f64 {
        match self.mode {
            Mode::Zero => 0.0,
            Mode::Random => self.unit(),
            _ => f64::from_bits(cycle(&F64_BITS, &mut self.c.f64)),
        }
    }

    fn f32(&mut self) -> f32 {
        match self.mode {
            Mode::Zero => 0.0,
            Mode::Random => self.unit() as f32,
            _ => f32::from_bits(cycle(&F32_BITS, &mut self.c.f32)),
        }
    }

    fn boolean(&mut self) -> bool {
        match self.mode {
            Mode::Zero => false,
            Mode::Random => self.u64_raw() & 1 == 1,
            _ => cycle(&[true, false], &mut self.c.bool),
        }
    }

    fn string(&mut self) -> String {
        match self.mode {
            Mode::Zero => String::new(),
            Mode::Random => {
                let n = self.u64_raw() % 9;
                (0..n)
                    .map(|_| ALPHABET[(self.u64_raw() % ALPHABET.len() as u64) as usize])
                    .collect()
            }
            _ => {
                let i = self.c.string % STRINGS.len();
                self.c.string += 1;
                if i == LONG_STRING_INDEX {
                    "x".repeat(300)
                } else {
                    STRINGS[i].to_owned()
                }
            }
        }
    }

    fn seq_len(&mut self) -> usize {
        match self.mode {
            Mode::Zero => 0,
            Mode::Random => (self.u64_raw() % 4) as usize,
            Mode::Long if self.depth == 0 => LONG_LEN,
            Mode::Long => LONG_INNER_LEN,
            Mode::Extreme => cycle(&SEQ_LENS, &mut self.c.seq),
        }
    }
}

macro_rules! int_fn {
    ($name:ident, $t:ty, $table:ident, $field:ident) => {
        fn $name(&mut self) -> $t {
            match self.mode {
                Mode::Zero => 0,
                Mode::Random => self.u64_raw() as $t,
                _ => cycle(&$table, &mut self.c.$field),
            }
        }
    };
}

impl Pattern {
    int_fn!(i8, i8, I8S, i8);
    int_fn!(u8, u8, U8S, u8);
    int_fn!(i16, i16, I16S, i16);
    int_fn!(u16, u16, U16S, u16);
    int_fn!(i32, i32, I32S, i32);
    int_fn!(u32, u32, U32S, u32);
    int_fn!(i64, i64, I64S, i64);
    int_fn!(u64, u64, U64S, u64);
}

/// Builds the value of `T` for `case`, and the structs it entered.
pub fn generate<T: DeserializeOwned>(
    case: &str,
) -> (T, Vec<(&'static str, &'static [&'static str])>) {
    let mut p = Pattern::new(case);
    let v = T::deserialize(&mut p).unwrap_or_else(|e| panic!("pattern for {case}: {e}"));
    (v, p.structs)
}

struct Elements<'a> {
    p: &'a mut Pattern,
    left: usize,
}

impl<'de> SeqAccess<'de> for Elements<'_> {
    type Error = Error;
    fn next_element_seed<S: DeserializeSeed<'de>>(
        &mut self,
        seed: S,
    ) -> Result<Option<S::Value>, Error> {
        if self.left == 0 {
            return Ok(None);
        }
        self.left -= 1;
        seed.deserialize(&mut *self.p).map(Some)
    }
    fn size_hint(&self) -> Option<usize> {
        Some(self.left)
    }
}

macro_rules! prim {
    ($de:ident, $visit:ident, $gen:ident) => {
        fn $de<V: Visitor<'de>>(self, v: V) -> Result<V::Value, Error> {
            let x = self.$gen();
            v.$visit(x)
        }
    };
}

impl<'de> de::Deserializer<'de> for &mut Pattern {
    type Error = Error;

    fn deserialize_any<V: Visitor<'de>>(self, _v: V) -> Result<V::Value, Error> {
        Err(de::Error::custom(
            "pattern: deserialize_any is not supported",
        ))
    }
    prim!(deserialize_bool, visit_bool, boolean);
    prim!(deserialize_i8, visit_i8, i8);
    prim!(deserialize_u8, visit_u8, u8);
    prim!(deserialize_i16, visit_i16, i16);
    prim!(deserialize_u16, visit_u16, u16);
    prim!(deserialize_i32, visit_i32, i32);
    prim!(deserialize_u32, visit_u32, u32);
    prim!(deserialize_i64, visit_i64, i64);
    prim!(deserialize_u64, visit_u64, u64);
    prim!(deserialize_f32, visit_f32, f32);
    prim!(deserialize_f64, visit_f64, f64);
    prim!(deserialize_string, visit_string, string);
    prim!(deserialize_str, visit_string, string);

    fn deserialize_byte_buf<V: Visitor<'de>>(self, v: V) -> Result<V::Value, Error> {
        let n = self.seq_len();
        let bytes: Vec<u8> = (0..n).map(|_| self.u8()).collect();
        v.visit_byte_buf(bytes)
    }
    fn deserialize_bytes<V: Visitor<'de>>(self, v: V) -> Result<V::Value, Error> {
        self.deserialize_byte_buf(v)
    }
    fn deserialize_seq<V: Visitor<'de>>(self, v: V) -> Result<V::Value, Error> {
        let n = self.seq_len();
        self.depth += 1;
        let r = v.visit_seq(Elements {
            p: &mut *self,
            left: n,
        });
        self.depth -= 1;
        r
    }
    fn deserialize_tuple<V: Visitor<'de>>(self, len: usize, v: V) -> Result<V::Value, Error> {
        v.visit_seq(Elements { p: self, left: len })
    }
    fn deserialize_struct<V: Visitor<'de>>(
        self,
        name: &'static str,
        fields: &'static [&'static str],
        v: V,
    ) -> Result<V::Value, Error> {
        self.structs.push((name, fields));
        v.visit_seq(Elements {
            p: self,
            left: fields.len(),
        })
    }
    fn deserialize_newtype_struct<V: Visitor<'de>>(
        self,
        _name: &'static str,
        v: V,
    ) -> Result<V::Value, Error> {
        v.visit_newtype_struct(self)
    }

    serde::forward_to_deserialize_any! {
        i128 u128 char option unit unit_struct tuple_struct map enum identifier ignored_any
    }
}
