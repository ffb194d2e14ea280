//! `sensor_msgs/msg/JointState` in ROS 2's CDR encoding (XCDR1, as rmw writes it), decoded by
//! a reader for this one message type:
//!
//! ```text
//! std_msgs/Header header   (builtin_interfaces/Time stamp: int32 sec, uint32 nanosec; string frame_id)
//! string[]  name
//! float64[] position
//! float64[] velocity
//! float64[] effort
//! ```
//!
//! A CDR message is a 4-byte encapsulation header (representation id: 0x0001 little endian,
//! 0x0000 big endian), then the fields, each aligned to its own size counted from the end of
//! that header; a string is a u32 length (with its NUL) and its bytes, a sequence a u32 count
//! and its elements.

/// One decoded message.
#[derive(Clone, Debug, PartialEq)]
pub struct JointState {
    /// `header.stamp.sec`.
    pub sec: i32,
    /// `header.stamp.nanosec`.
    pub nanosec: u32,
    /// Joint names, in the message's order.
    pub name: Vec<String>,
    /// Positions, rad (m for a prismatic joint); one per name.
    pub position: Vec<f64>,
    /// Velocities, rad/s; empty when not published.
    pub velocity: Vec<f64>,
    /// Efforts, N·m (or motor currents, as some drivers publish); empty when not published.
    pub effort: Vec<f64>,
}

impl JointState {
    /// The header stamp in seconds: the decimal `sec.nanosec` rounded once to f64, so a time
    /// written as text and as a stamp gives the same number.
    pub fn stamp(&self) -> f64 {
        seconds(i64::from(self.sec), u64::from(self.nanosec))
    }
}

/// `sec + nanosec·1e-9` as the nearest f64 to that decimal (one rounding, as a text parser),
/// written into a buffer on the stack: no allocation per message.
pub fn seconds(sec: i64, nanosec: u64) -> f64 {
    use std::io::Write;
    let total = i128::from(sec) * 1_000_000_000 + i128::from(nanosec);
    let (whole, frac) = (
        total / 1_000_000_000,
        (total % 1_000_000_000).unsigned_abs(),
    );
    // −1 s + 0.5e9 ns is −0.5 s: the sign stands before a zero whole part too.
    let sign = if total < 0 && whole == 0 { "-" } else { "" };
    let mut buf = [0u8; 48];
    let mut w = std::io::Cursor::new(&mut buf[..]);
    match write!(w, "{sign}{whole}.{frac:09}") {
        Ok(()) => {
            let n = w.position() as usize;
            fast_float2::parse::<f64, _>(&buf[..n]).unwrap_or(f64::NAN)
        }
        Err(_) => f64::NAN,
    }
}

/// Why a message could not be decoded.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum CdrError {
    /// The message ends inside a field.
    #[error("the message ends inside `{0}` (truncated)")]
    Truncated(&'static str),
    /// The encapsulation header is not plain CDR.
    #[error("encapsulation {0:#06x}: expected plain CDR (0x0000 or 0x0001)")]
    Encapsulation(u16),
    /// A string is not UTF-8 or lacks its NUL.
    #[error("`{0}` is not a NUL-terminated UTF-8 string")]
    BadString(&'static str),
}

struct Cursor<'a> {
    body: &'a [u8],
    at: usize,
    little: bool,
}

impl<'a> Cursor<'a> {
    fn align(&mut self, n: usize) {
        self.at = self.at.div_ceil(n) * n;
    }

    fn bytes(&mut self, n: usize, field: &'static str) -> Result<&'a [u8], CdrError> {
        let end = self.at.checked_add(n).ok_or(CdrError::Truncated(field))?;
        let b = self
            .body
            .get(self.at..end)
            .ok_or(CdrError::Truncated(field))?;
        self.at = end;
        Ok(b)
    }

    fn u32(&mut self, field: &'static str) -> Result<u32, CdrError> {
        self.align(4);
        let b: [u8; 4] = self
            .bytes(4, field)?
            .try_into()
            .map_err(|_| CdrError::Truncated(field))?;
        Ok(if self.little {
            u32::from_le_bytes(b)
        } else {
            u32::from_be_bytes(b)
        })
    }

    fn f64(&mut self, field: &'static str) -> Result<f64, CdrError> {
        self.align(8);
        let b: [u8; 8] = self
            .bytes(8, field)?
            .try_into()
            .map_err(|_| CdrError::Truncated(field))?;
        Ok(if self.little {
            f64::from_le_bytes(b)
        } else {
            f64::from_be_bytes(b)
        })
    }

    fn string(&mut self, field: &'static str) -> Result<String, CdrError> {
        let n = self.u32(field)? as usize;
        let b = self.bytes(n, field)?;
        match b.split_last() {
            Some((0, s)) => std::str::from_utf8(s)
                .map(str::to_string)
                .map_err(|_| CdrError::BadString(field)),
            // An empty string may be written with length 0 by some writers.
            None => Ok(String::new()),
            _ => Err(CdrError::BadString(field)),
        }
    }

    /// A sequence's count, bounded by what is left (a corrupt count never allocates).
    fn count(&mut self, field: &'static str, min_size: usize) -> Result<usize, CdrError> {
        let n = self.u32(field)? as usize;
        if n.saturating_mul(min_size) > self.body.len().saturating_sub(self.at) {
            return Err(CdrError::Truncated(field));
        }
        Ok(n)
    }

    fn doubles(&mut self, field: &'static str) -> Result<Vec<f64>, CdrError> {
        let n = self.count(field, 8)?;
        (0..n).map(|_| self.f64(field)).collect()
    }
}

/// Decodes one CDR-encoded `sensor_msgs/msg/JointState`.
///
/// # Errors
/// [`CdrError`] for a truncated message, another encapsulation or a bad string.
pub fn decode(data: &[u8]) -> Result<JointState, CdrError> {
    let head = data.get(..4).ok_or(CdrError::Truncated("encapsulation"))?;
    let kind = u16::from_be_bytes([head[0], head[1]]);
    let little = match kind {
        0x0001 => true,
        0x0000 => false,
        other => return Err(CdrError::Encapsulation(other)),
    };
    let mut c = Cursor {
        body: &data[4..],
        at: 0,
        little,
    };
    let sec = c.u32("header.stamp.sec")? as i32;
    let nanosec = c.u32("header.stamp.nanosec")?;
    let _frame_id = c.string("header.frame_id")?;
    let n = c.count("name", 4)?;
    let name = (0..n)
        .map(|_| c.string("name"))
        .collect::<Result<Vec<_>, _>>()?;
    Ok(JointState {
        sec,
        nanosec,
        name,
        position: c.doubles("position")?,
        velocity: c.doubles("velocity")?,
        effort: c.doubles("effort")?,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A message laid out by hand from the CDR rules (the fixtures' bags are written by the
    /// independent Python `mcap-ros2-support` writer and checked in `tests/bags.rs`).
    fn message() -> Vec<u8> {
        let mut m = vec![0x00, 0x01, 0x00, 0x00];
        m.extend(7i32.to_le_bytes());
        m.extend(250_000_000u32.to_le_bytes());
        m.extend(5u32.to_le_bytes());
        m.extend(b"base\0");
        m.extend([0; 3]); // to 4
        m.extend(2u32.to_le_bytes());
        m.extend(3u32.to_le_bytes());
        m.extend(b"j1\0");
        m.extend([0; 1]);
        m.extend(3u32.to_le_bytes());
        m.extend(b"j2\0");
        m.extend([0; 1]);
        m.extend(2u32.to_le_bytes()); // position count, at body offset 40
        m.extend([0; 4]); // doubles align to 8
        m.extend(0.5f64.to_le_bytes());
        m.extend((-1.25f64).to_le_bytes());
        m.extend(0u32.to_le_bytes()); // no velocity
        m.extend(2u32.to_le_bytes());
        m.extend(3.0f64.to_le_bytes());
        m.extend(4.0f64.to_le_bytes());
        m
    }

    #[test]
    fn a_hand_laid_message_decodes_field_for_field() {
        let js = decode(&message()).unwrap();
        assert_eq!(js.name, ["j1", "j2"]);
        assert_eq!(js.position, [0.5, -1.25]);
        assert!(js.velocity.is_empty());
        assert_eq!(js.effort, [3.0, 4.0]);
        assert_eq!(js.stamp(), 7.25);
    }

    #[test]
    fn every_truncation_is_an_error_never_a_panic() {
        let m = message();
        for n in 0..m.len() {
            assert!(decode(&m[..n]).is_err(), "{n} bytes");
        }
    }

    #[test]
    fn a_stamp_is_its_decimal_rounded_once() {
        assert_eq!(seconds(2, 844_000_000), "2.844".parse::<f64>().unwrap());
        assert_eq!(seconds(0, 1_000_000), 0.001);
        assert_eq!(seconds(-1, 500_000_000), -0.5);
        assert_eq!(seconds(-2, 250_000_000), -1.75);
    }
}
