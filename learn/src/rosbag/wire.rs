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

    fn take<const N: usize>(&mut self, field: &str) -> WireResult<[u8; N]> {
        self.align(N, field)?;
        let Some(bytes) = self.data.get(self.pos..self.pos + N) else {
            return err(
                field,
                format!(
                    "the message ends: {N} bytes needed at offset {}, {} left",
                    self.pos,
                    self.remaining()
                ),
            );
        };
        let mut out = [0u8; N];
        out.copy_from_slice(bytes);
        if self.big_endian {
            out.reverse();
        }
        self.pos += N;
        Ok(out)
    }

    pub fn u8(&mut self, field: &str) -> WireResult<u8> {
        Ok(self.take::<1>(field)?[0])
    }

    pub fn u32(&mut self, field: &str) -> WireResult<u32> {
        Ok(u32::from_le_bytes(self.take(field)?))
    }

    pub fn i32(&mut self, field: &str) -> WireResult<i32> {
        Ok(i32::from_le_bytes(self.take(field)?))
    }

    pub fn f32(&mut self, field: &str) -> WireResult<f32> {
        Ok(f32::from_le_bytes(self.take(field)?))
    }

    pub fn f64(&mut self, field: &str) -> WireResult<f64> {
        Ok(f64::from_le_bytes(self.take(field)?))
    }

    /// A length prefix of a sequence of `count` elements of `size` bytes each (for a
    /// structure, a lower bound of its size), checked against the bytes that remain (after
    /// the first element's alignment, for a primitive of 2, 4 or 8 bytes).
    pub fn seq_len(&mut self, field: &str, size: usize) -> WireResult<usize> {
        let n = self.u32(field)? as usize;
        let pad = if self.aligned && matches!(size, 2 | 4 | 8) && n > 0 {
            (size - (self.pos - self.origin) % size) % size
        } else {
            0
        };
        let need = n.checked_mul(size).and_then(|b| b.checked_add(pad));
        match need {
            Some(need) if need <= self.remaining() => Ok(n),
            _ => err(
                field,
                format!(
                    "claims {n} elements ({} bytes each) but only {} bytes remain",
                    size,
                    self.remaining()
                ),
            ),
        }
    }

    /// A string: CDR counts its NUL terminator, ROS 1 has none.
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
        out.reserve(n);
        self.align(4, field)?;
        let bytes = self
            .data
            .get(self.pos..self.pos + 4 * n)
            .unwrap_or_default();
        for c in bytes.chunks_exact(4) {
            let mut b = [c[0], c[1], c[2], c[3]];
            if self.big_endian {
                b.reverse();
            }
            out.push(f32::from_le_bytes(b));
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
