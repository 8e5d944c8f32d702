//! Bounds-checked readers of the two wire formats of ROS messages: CDR (XCDR1, as ROS 2 writes
//! it: a 4-byte encapsulation header, then little- or big-endian fields aligned to their size
//! relative to the end of that header) and ROS 1 serialisation (little-endian, packed).
//!
//! Every read checks the bytes that remain first, and a sequence's claimed length is checked
//! against them before anything is allocated, so a hostile length costs nothing.

use std::fmt;

/// Why a message does not decode: the field being read and what was wrong.
#[derive(Debug, Clone, PartialEq)]
pub struct WireError {
    pub field: String,
    pub message: String,
}

impl fmt::Display for WireError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "field '{}': {}", self.field, self.message)
    }
}

pub type WireResult<T> = Result<T, WireError>;

fn err<T>(field: &str, message: impl Into<String>) -> WireResult<T> {
    Err(WireError {
        field: field.to_string(),
        message: message.into(),
    })
}

/// The two serialisations.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Encoding {
    /// ROS 2: CDR with its encapsulation header.
    Cdr,
    /// ROS 1: packed little-endian.
    Ros1,
    /// JSON text (MCAP's `json` message encoding; trp's own tick channel).
    Json,
}

/// A cursor over one serialised message.
pub struct Reader<'a> {
    data: &'a [u8],
    pos: usize,
    /// Where CDR alignment counts from (after the encapsulation header).
    origin: usize,
    big_endian: bool,
    aligned: bool,
    /// ROS 1 headers carry a sequence number; ROS 2 ones do not.
    ros1: bool,
}

impl<'a> Reader<'a> {
    /// A reader of `data` in `encoding`; a CDR message must start with a plain-CDR
    /// encapsulation header (0x0000 big-endian or 0x0001 little-endian).
    pub fn new(data: &'a [u8], encoding: Encoding) -> WireResult<Self> {
        match encoding {
            Encoding::Ros1 => Ok(Self {
                data,
                pos: 0,
                origin: 0,
                big_endian: false,
                aligned: false,
                ros1: true,
            }),
            Encoding::Cdr => {
                let Some(head) = data.get(..4) else {
                    return err(
                        "(encapsulation)",
                        format!("a CDR message needs 4 header bytes, found {}", data.len()),
                    );
                };
                let big_endian = match (head[0], head[1]) {
                    (0, 0) => true,
                    (0, 1) => false,
                    (a, b) => {
                        return err(
                            "(encapsulation)",
                            format!(
                                "encapsulation 0x{a:02x}{b:02x} is not plain CDR \
                                 (0x0000 or 0x0001; XCDR2 is not supported)"
                            ),
                        )
                    }
                };
                Ok(Self {
                    data,
                    pos: 4,
                    origin: 4,
                    big_endian,
                    aligned: true,
                    ros1: false,
                })
            }
            Encoding::Json => err("(encoding)", "a JSON message has no binary fields to read"),
        }
    }

    pub fn is_ros1(&self) -> bool {
        self.ros1
    }

    /// Bytes not yet read.
    pub fn remaining(&self) -> usize {
        self.data.len().saturating_sub(self.pos)
    }

    #[inline]
    fn align(&mut self, size: usize, field: &str) -> WireResult<()> {
        if self.aligned && size > 1 {
            let rel = self.pos - self.origin;
            let pad = (size - rel % size) % size;
            if pad > self.remaining() {
                return err(field, "the message ends inside alignment padding");
            }
            self.pos += pad;
        }
        Ok(())
    }

    /// The next `N` bytes (1, 2, 4 or 8) after CDR alignment, in little-endian order. Inlined
    /// into every field read, with the error built out of line: this is most of decoding.
    #[inline]
    fn take<const N: usize>(&mut self, field: &str) -> WireResult<[u8; N]> {
        // Padding up to a multiple of N from the origin; N is a power of two.
        let pad = if self.aligned {
            (self.pos - self.origin).wrapping_neg() % N
        } else {
            0
        };
        let start = self.pos + pad;
        let Some(bytes) = self.data.get(start..start + N) else {
            return Err(self.short(N, pad, field));
        };
        let mut out = [0u8; N];
        out.copy_from_slice(bytes);
        if self.big_endian {
            out.reverse();
        }
        self.pos = start + N;
        Ok(out)
    }

    #[cold]
    #[inline(never)]
    fn short(&self, n: usize, pad: usize, field: &str) -> WireError {
        let message = if pad > self.remaining() {
            "the message ends inside alignment padding".to_string()
        } else {
            format!(
                "the message ends: {n} bytes needed at offset {}, {} left",
                self.pos + pad,
                self.remaining() - pad
            )
        };
        WireError {
            field: field.to_string(),
            message,
        }
    }

    #[inline]
    pub fn u8(&mut self, field: &str) -> WireResult<u8> {
        Ok(self.take::<1>(field)?[0])
    }

    #[inline]
    pub fn u32(&mut self, field: &str) -> WireResult<u32> {
        Ok(u32::from_le_bytes(self.take(field)?))
    }

    #[inline]
    pub fn i32(&mut self, field: &str) -> WireResult<i32> {
        Ok(i32::from_le_bytes(self.take(field)?))
    }

    #[inline]
    pub fn f32(&mut self, field: &str) -> WireResult<f32> {
        Ok(f32::from_le_bytes(self.take(field)?))
    }

    #[inline]
    pub fn f64(&mut self, field: &str) -> WireResult<f64> {
        Ok(f64::from_le_bytes(self.take(field)?))
    }

    /// A length prefix of a sequence of `count` elements of `size` bytes each (for a
    /// structure, a lower bound of its size), checked against the bytes that remain (after
    /// the first element's alignment, for a primitive of 2, 4 or 8 bytes).
    #[inline]
    pub fn seq_len(&mut self, field: &str, size: usize) -> WireResult<usize> {
        let n = self.u32(field)? as usize;
        let pad = if self.aligned && matches!(size, 2 | 4 | 8) && n > 0 {
            (self.pos - self.origin).wrapping_neg() % size
        } else {
            0
        };
        let need = n.checked_mul(size).and_then(|b| b.checked_add(pad));
        match need {
            Some(need) if need <= self.remaining() => Ok(n),
            _ => Err(self.too_long(field, n, size)),
        }
    }

    #[cold]
    #[inline(never)]
    fn too_long(&self, field: &str, n: usize, size: usize) -> WireError {
        WireError {
            field: field.to_string(),
            message: format!(
                "claims {n} elements ({size} bytes each) but only {} bytes remain",
                self.remaining()
            ),
        }
    }

    /// A string: CDR counts its NUL terminator, ROS 1 has none.
    #[inline]
    pub fn string(&mut self, field: &str) -> WireResult<String> {
        let n = self.seq_len(field, 1)?;
        let bytes = self.data.get(self.pos..self.pos + n).unwrap_or_default();
        self.pos += n;
        let text = if self.ros1 {
            bytes
        } else {
            match bytes.split_last() {
                Some((0, text)) => text,
                Some(_) => return err(field, "a CDR string must end in NUL"),
                None => bytes,
            }
        };
        String::from_utf8(text.to_vec()).or_else(|_| err(field, "not UTF-8"))
    }

    /// A sequence of f32 (LaserScan ranges), decoded into `out` (cleared first).
    pub fn f32_seq_into(&mut self, field: &str, out: &mut Vec<f32>) -> WireResult<()> {
        let n = self.seq_len(field, 4)?;
        out.clear();
        self.align(4, field)?;
        let bytes = self
            .data
            .get(self.pos..self.pos + 4 * n)
            .unwrap_or_default();
        // One exact-size extend per byte order (no per-element growth check or branch), which
        // the compiler turns into a plain copy loop: the ranges are most of a bag's bytes.
        let word = |c: &[u8]| [c[0], c[1], c[2], c[3]];
        if self.big_endian {
            out.extend(bytes.chunks_exact(4).map(|c| f32::from_be_bytes(word(c))));
        } else {
            out.extend(bytes.chunks_exact(4).map(|c| f32::from_le_bytes(word(c))));
        }
        self.pos += 4 * n;
        Ok(())
    }

    /// Skip a sequence of elements of `size` bytes.
    pub fn skip_seq(&mut self, field: &str, size: usize) -> WireResult<()> {
        let n = self.seq_len(field, size)?;
        if n > 0 {
            self.align(size, field)?;
            self.pos += n * size;
        }
        Ok(())
    }

    /// Skip `n` f64 fields (a covariance matrix).
    pub fn skip_f64s(&mut self, field: &str, n: usize) -> WireResult<()> {
        self.align(8, field)?;
        if n * 8 > self.remaining() {
            return err(field, "the message ends inside a fixed-size array");
        }
        self.pos += n * 8;
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn cdr_aligns_relative_to_the_header_and_checks_lengths() {
        // LE header, u8 1, pad 3, u32 7, pad 0, f64 at offset 8 (relative).
        let mut m = vec![0, 1, 0, 0, 1, 0, 0, 0, 7, 0, 0, 0];
        m.extend(2.5f64.to_le_bytes());
        let mut r = Reader::new(&m, Encoding::Cdr).unwrap();
        assert_eq!(r.u8("a").unwrap(), 1);
        assert_eq!(r.u32("b").unwrap(), 7);
        assert_eq!(r.f64("c").unwrap(), 2.5);
        assert!(r.u8("d").unwrap_err().message.contains("ends"));
        // A sequence claiming a billion floats.
        let m = [0, 1, 0, 0, 0, 0xCA, 0x9A, 0x3B];
        let mut r = Reader::new(&m, Encoding::Cdr).unwrap();
        let e = r.f32_seq_into("ranges", &mut Vec::new()).unwrap_err();
        assert_eq!(e.field, "ranges");
        assert!(e.message.contains("1000000000 elements"), "{e}");
    }

    #[test]
    fn strings_in_both_encodings() {
        let cdr = [0, 1, 0, 0, 3, 0, 0, 0, b'h', b'i', 0];
        assert_eq!(
            Reader::new(&cdr, Encoding::Cdr)
                .unwrap()
                .string("s")
                .unwrap(),
            "hi"
        );
        let ros1 = [2, 0, 0, 0, b'h', b'i'];
        assert_eq!(
            Reader::new(&ros1, Encoding::Ros1)
                .unwrap()
                .string("s")
                .unwrap(),
            "hi"
        );
        let big = [0, 0, 0, 0, 0, 0, 0, 3, b'h', b'i', 0];
        assert_eq!(
            Reader::new(&big, Encoding::Cdr)
                .unwrap()
                .string("s")
                .unwrap(),
            "hi"
        );
        assert!(Reader::new(&[0, 2, 0, 0], Encoding::Cdr).is_err());
        assert!(Reader::new(&[0, 1], Encoding::Cdr).is_err());
    }
}
