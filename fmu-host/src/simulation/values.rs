//! Values of every type of both standards, as a run moves them: parsed from text (start values),
//! converted from an input table's numbers, read in groups into buffers made once, and kept per
//! column of the results.

use super::inputs::Cell;

/// The type of a variable, in the names of FMI 3.0 (FMI 2.0's Real is `Float64`, its Integer
/// `Int32`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub(crate) enum Kind {
    Float64,
    Float32,
    Int8,
    UInt8,
    Int16,
    UInt16,
    Int32,
    UInt32,
    Int64,
    UInt64,
    Boolean,
    String,
    Binary,
    /// FMI 2.0's is an Integer at the ABI, FMI 3.0's an Int64.
    Enumeration,
    Clock,
}

/// Values of one type, for a call's references: one per scalar, one per element of an array.
#[derive(Debug, Clone, PartialEq)]
pub(crate) enum Buffer {
    F64(Vec<f64>),
    F32(Vec<f32>),
    I8(Vec<i8>),
    U8(Vec<u8>),
    I16(Vec<i16>),
    U16(Vec<u16>),
    I32(Vec<i32>),
    U32(Vec<u32>),
    I64(Vec<i64>),
    U64(Vec<u64>),
    Bool(Vec<bool>),
    Text(Vec<String>),
    Bytes(Vec<Vec<u8>>),
}

/// The values of one column of the results, over the rows.
#[derive(Debug, Clone, PartialEq)]
pub enum Series {
    /// Float64 (Real).
    Float64(Vec<f64>),
    /// Float32.
    Float32(Vec<f32>),
    /// Every signed integer type and Enumeration, widened (exactly).
    Int(Vec<i64>),
    /// Every unsigned integer type, widened (exactly).
    UInt(Vec<u64>),
    /// Boolean.
    Boolean(Vec<bool>),
    /// String.
    Text(Vec<String>),
    /// Binary.
    Bytes(Vec<Vec<u8>>),
}

impl Series {
    /// The number of rows.
    pub fn len(&self) -> usize {
        match self {
            Series::Float64(v) => v.len(),
            Series::Float32(v) => v.len(),
            Series::Int(v) => v.len(),
            Series::UInt(v) => v.len(),
            Series::Boolean(v) => v.len(),
            Series::Text(v) => v.len(),
            Series::Bytes(v) => v.len(),
        }
    }

    /// Whether there are no rows.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    pub(crate) fn reserve(&mut self, rows: usize) {
        match self {
            Series::Float64(v) => v.reserve(rows),
            Series::Float32(v) => v.reserve(rows),
            Series::Int(v) => v.reserve(rows),
            Series::UInt(v) => v.reserve(rows),
            Series::Boolean(v) => v.reserve(rows),
            Series::Text(v) => v.reserve(rows),
            Series::Bytes(v) => v.reserve(rows),
        }
    }

    /// Row `row` as a number, where the type is numeric or Boolean (1 for true); `None` for text
    /// and bytes.
    pub fn number(&self, row: usize) -> Option<f64> {
        Some(match self {
            Series::Float64(v) => v[row],
            Series::Float32(v) => f64::from(v[row]),
            Series::Int(v) => v[row] as f64,
            Series::UInt(v) => v[row] as f64,
            Series::Boolean(v) => f64::from(u8::from(v[row])),
            Series::Text(_) | Series::Bytes(_) => return None,
        })
    }

    /// Row `row` as text: a float in the shortest form that reads back the same, a Boolean as
    /// 0 or 1 (fmpy's CSV), bytes in hexadecimal.
    pub fn text(&self, row: usize) -> String {
        match self {
            Series::Float64(v) => format!("{:?}", v[row]),
            Series::Float32(v) => format!("{:?}", v[row]),
            Series::Int(v) => v[row].to_string(),
            Series::UInt(v) => v[row].to_string(),
            Series::Boolean(v) => u8::from(v[row]).to_string(),
            Series::Text(v) => v[row].clone(),
            Series::Bytes(v) => v[row].iter().map(|b| format!("{b:02x}")).collect(),
        }
    }
}

impl Kind {
    /// A float type: an input of it may vary continuously (interpolated linearly).
    pub(crate) fn is_float(self) -> bool {
        matches!(self, Kind::Float64 | Kind::Float32)
    }

    /// A buffer of `n` values of this type; FMI 2.0's Enumeration is an Int32 at the ABI.
    pub(crate) fn buffer(self, n: usize, fmi3: bool) -> Buffer {
        match self {
            Kind::Float64 => Buffer::F64(vec![0.0; n]),
            Kind::Float32 => Buffer::F32(vec![0.0; n]),
            Kind::Int8 => Buffer::I8(vec![0; n]),
            Kind::UInt8 => Buffer::U8(vec![0; n]),
            Kind::Int16 => Buffer::I16(vec![0; n]),
            Kind::UInt16 => Buffer::U16(vec![0; n]),
            Kind::Int32 => Buffer::I32(vec![0; n]),
            Kind::Enumeration if !fmi3 => Buffer::I32(vec![0; n]),
            Kind::UInt32 => Buffer::U32(vec![0; n]),
            Kind::Int64 | Kind::Enumeration => Buffer::I64(vec![0; n]),
            Kind::UInt64 => Buffer::U64(vec![0; n]),
            Kind::Boolean | Kind::Clock => Buffer::Bool(vec![false; n]),
            Kind::String => Buffer::Text(vec![String::new(); n]),
            Kind::Binary => Buffer::Bytes(vec![Vec::new(); n]),
        }
    }
}

/// An input table's number as a value of integer type `T`: a whole number in its range.
fn whole<T: TryFrom<i128>>(x: Cell) -> Option<T> {
    let n = match x {
        Cell::Whole(n) => n,
        Cell::Float(x) if x.fract() == 0.0 && x.abs() <= 2f64.powi(64) => x as i128,
        Cell::Float(_) => return None,
    };
    T::try_from(n).ok()
}

/// `$body` for each numeric buffer, with `$v` its values and `$t` their type.
macro_rules! each_numeric {
    ($buffer:expr, $v:ident, $t:ident => $body:expr, $other:pat => $rest:expr) => {
        match $buffer {
            Buffer::F64($v) => {
                type $t = f64;
                $body
            }
            Buffer::F32($v) => {
                type $t = f32;
                $body
            }
            Buffer::I8($v) => {
                type $t = i8;
                $body
            }
            Buffer::U8($v) => {
                type $t = u8;
                $body
            }
            Buffer::I16($v) => {
                type $t = i16;
                $body
            }
            Buffer::U16($v) => {
                type $t = u16;
                $body
            }
            Buffer::I32($v) => {
                type $t = i32;
                $body
            }
            Buffer::U32($v) => {
                type $t = u32;
                $body
            }
            Buffer::I64($v) => {
                type $t = i64;
                $body
            }
            Buffer::U64($v) => {
                type $t = u64;
                $body
            }
            $other => $rest,
        }
    };
}

/// A number of an input table as a value of the buffer's type: `None` where it is no value of
/// it (a fraction for an integer, one out of range, a Boolean other than 0 or 1).
pub(crate) trait FromNumber: Sized {
    fn from_number(x: Cell) -> Option<Self>;
}

macro_rules! from_number_whole {
    ($($t:ty)*) => {$(
        impl FromNumber for $t {
            fn from_number(x: Cell) -> Option<$t> {
                whole(x)
            }
        }
    )*};
}
from_number_whole!(i8 u8 i16 u16 i32 u32 i64 u64);

impl FromNumber for f64 {
    fn from_number(x: Cell) -> Option<f64> {
        Some(x.as_f64())
    }
}

impl FromNumber for f32 {
    fn from_number(x: Cell) -> Option<f32> {
        // A Float32 input takes the nearest float; one beyond its range is no Float32.
        let x = x.as_f64();
        let y = x as f32;
        (y.is_finite() || !x.is_finite()).then_some(y)
    }
}

impl Buffer {
    /// The number of values.
    pub(crate) fn len(&self) -> usize {
        each_numeric!(self, v, _T => v.len(), other => match other {
            Buffer::Bool(v) => v.len(),
            Buffer::Text(v) => v.len(),
            Buffer::Bytes(v) => v.len(),
            _ => unreachable!("every numeric buffer is matched above"),
        })
    }

    /// Value `k` set from an input table's number; `Err` with the rule it breaks.
    pub(crate) fn set_number(&mut self, k: usize, x: Cell) -> Result<(), &'static str> {
        each_numeric!(self, v, T => {
            v[k] = T::from_number(x).ok_or("not a value of the type (a whole number in its range for an integer)")?;
            Ok(())
        }, other => match other {
            Buffer::Bool(v) if x.as_f64() == 0.0 || x.as_f64() == 1.0 => {
                v[k] = x.as_f64() == 1.0;
                Ok(())
            }
            Buffer::Bool(_) => Err("a Boolean is 0 or 1"),
            _ => Err("a String or Binary input is not given in a table of numbers"),
        })
    }

    /// Every value parsed from `text`: the elements separated by white space (one for a scalar;
    /// a String's text taken whole), a Boolean as true, false, 1 or 0, a Binary in hexadecimal.
    pub(crate) fn parse(&mut self, text: &str) -> Result<(), String> {
        let n = self.len();
        if let Buffer::Text(v) = self {
            if n == 1 {
                v[0] = text.to_string();
                return Ok(());
            }
        }
        let words: Vec<&str> = text.split_whitespace().collect();
        if words.len() != n {
            return Err(format!(
                "{} value{} given where the variable has {n}",
                words.len(),
                if words.len() == 1 { "" } else { "s" }
            ));
        }
        fn each<T: std::str::FromStr>(v: &mut [T], words: &[&str]) -> Result<(), String> {
            for (slot, w) in v.iter_mut().zip(words) {
                *slot = w
                    .parse()
                    .map_err(|_| format!("{w:?} is not a value of its type"))?;
            }
            Ok(())
        }
        each_numeric!(self, v, _T => each(v, &words), other => match other {
            Buffer::Bool(v) => {
                for (slot, w) in v.iter_mut().zip(&words) {
                    *slot = match *w {
                        "true" | "1" => true,
                        "false" | "0" => false,
                        _ => return Err(format!("{w:?} is not a Boolean (true, false, 1 or 0)")),
                    };
                }
                Ok(())
            }
            Buffer::Text(v) => {
                for (slot, w) in v.iter_mut().zip(&words) {
                    *slot = w.to_string();
                }
                Ok(())
            }
            Buffer::Bytes(v) => {
                for (slot, w) in v.iter_mut().zip(&words) {
                    *slot = hex(w).ok_or(format!("{w:?} is not bytes in hexadecimal (two digits a byte)"))?;
                }
                Ok(())
            }
            _ => unreachable!("every numeric buffer is matched above"),
        })
    }

    /// The column of results each value of this buffer goes to.
    pub(crate) fn series(&self) -> Series {
        match self {
            Buffer::F64(_) => Series::Float64(vec![]),
            Buffer::F32(_) => Series::Float32(vec![]),
            Buffer::I8(_) | Buffer::I16(_) | Buffer::I32(_) | Buffer::I64(_) => Series::Int(vec![]),
            Buffer::U8(_) | Buffer::U16(_) | Buffer::U32(_) | Buffer::U64(_) => {
                Series::UInt(vec![])
            }
            Buffer::Bool(_) => Series::Boolean(vec![]),
            Buffer::Text(_) => Series::Text(vec![]),
            Buffer::Bytes(_) => Series::Bytes(vec![]),
        }
    }

    /// Value `k` appended to column `columns[slots[k]]`, made by [`Buffer::series`].
    pub(crate) fn append_to(&self, columns: &mut [Series], slots: &[usize]) {
        fn each<A: Clone, B: From<A>>(
            values: &[A],
            columns: &mut [Series],
            slots: &[usize],
            pick: fn(&mut Series) -> Option<&mut Vec<B>>,
        ) {
            for (x, &slot) in values.iter().zip(slots) {
                if let Some(c) = pick(&mut columns[slot]) {
                    c.push(B::from(x.clone()));
                }
            }
        }
        macro_rules! pick {
            ($variant:ident) => {
                |s| match s {
                    Series::$variant(c) => Some(c),
                    _ => None,
                }
            };
        }
        match self {
            Buffer::F64(v) => each(v, columns, slots, pick!(Float64)),
            Buffer::F32(v) => each(v, columns, slots, pick!(Float32)),
            Buffer::I8(v) => each(v, columns, slots, pick!(Int)),
            Buffer::I16(v) => each(v, columns, slots, pick!(Int)),
            Buffer::I32(v) => each(v, columns, slots, pick!(Int)),
            Buffer::I64(v) => each(v, columns, slots, pick!(Int)),
            Buffer::U8(v) => each(v, columns, slots, pick!(UInt)),
            Buffer::U16(v) => each(v, columns, slots, pick!(UInt)),
            Buffer::U32(v) => each(v, columns, slots, pick!(UInt)),
            Buffer::U64(v) => each(v, columns, slots, pick!(UInt)),
            Buffer::Bool(v) => each(v, columns, slots, pick!(Boolean)),
            Buffer::Text(v) => each(v, columns, slots, pick!(Text)),
            Buffer::Bytes(v) => each(v, columns, slots, pick!(Bytes)),
        }
    }
}

/// Bytes from hexadecimal text, two digits a byte: the reading of a Binary's start value.
fn hex(text: &str) -> Option<Vec<u8>> {
    model_description::fmi3::BinaryStart {
        value: text.to_string(),
    }
    .bytes()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn an_input_number_is_a_value_of_the_type_or_refused() {
        let mut b = Kind::UInt8.buffer(1, true);
        assert_eq!(b.set_number(0, Cell::Whole(255)), Ok(()));
        assert!(b.set_number(0, Cell::Float(256.0)).is_err());
        assert!(b.set_number(0, Cell::Float(1.5)).is_err());
        assert!(b.set_number(0, Cell::Whole(-1)).is_err());
        let mut b = Kind::UInt64.buffer(1, true);
        assert_eq!(b.set_number(0, Cell::Whole(u64::MAX.into())), Ok(()));
        assert_eq!(b, Buffer::U64(vec![u64::MAX]));
        assert!(b
            .set_number(0, Cell::Whole(i128::from(u64::MAX) + 1))
            .is_err());
        let mut b = Kind::Boolean.buffer(1, true);
        assert!(b.set_number(0, Cell::Whole(2)).is_err());
        assert_eq!(b.set_number(0, Cell::Whole(1)), Ok(()));
        let mut b = Kind::Float32.buffer(1, true);
        assert!(b.set_number(0, Cell::Float(1e300)).is_err());
        assert_eq!(b.set_number(0, Cell::Float(0.5)), Ok(()));
    }

    #[test]
    fn start_values_parse_by_type_with_the_count_checked() {
        let mut b = Kind::Int16.buffer(3, true);
        assert_eq!(b.parse("1 -2 3"), Ok(()));
        assert_eq!(b, Buffer::I16(vec![1, -2, 3]));
        assert!(b
            .parse("1 2")
            .unwrap_err()
            .contains("2 values given where the variable has 3"));
        assert!(b
            .parse("1 2 40000")
            .unwrap_err()
            .contains("\"40000\" is not a value"));
        let mut b = Kind::Binary.buffer(1, true);
        assert_eq!(b.parse("00ff"), Ok(()));
        assert_eq!(b, Buffer::Bytes(vec![vec![0, 255]]));
        assert!(b.parse("0f0").is_err());
        let mut b = Kind::String.buffer(1, true);
        assert_eq!(b.parse("two words"), Ok(()));
        assert_eq!(b, Buffer::Text(vec!["two words".into()]));
        let mut b = Kind::Enumeration.buffer(1, false);
        assert_eq!(b.parse("2"), Ok(()));
        assert_eq!(b, Buffer::I32(vec![2]));
    }

    #[test]
    fn values_go_to_their_columns_and_print_as_they_read_back() {
        let b = Buffer::F32(vec![0.1, 2.0]);
        let mut columns = vec![b.series(), b.series()];
        b.append_to(&mut columns, &[0, 1]);
        assert_eq!(columns[0].text(0), "0.1");
        assert_eq!(columns[1].number(0), Some(2.0));
        let b = Buffer::U64(vec![u64::MAX]);
        let mut columns = vec![b.series()];
        b.append_to(&mut columns, &[0]);
        assert_eq!(columns[0].text(0), "18446744073709551615");
        let b = Buffer::Bytes(vec![vec![0xab, 1]]);
        let mut columns = vec![b.series()];
        b.append_to(&mut columns, &[0]);
        assert_eq!(columns[0].text(0), "ab01");
    }
}
