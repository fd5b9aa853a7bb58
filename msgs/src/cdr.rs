//! CDR encoding as ROS 2 puts it on the wire: a 4-byte encapsulation header, then the
//! plain-CDR body (alignment counted from the start of the body).
//!
//! The body is written by `cdr-encoding`, the serializer RustDDS 0.15 (and so ros2-client)
//! uses on the wire, so [`to_vec`] gives the very bytes a folla node sends; the tests compare
//! them with the `rosbags` Jazzy typestore. Like RustDDS, [`to_vec`] writes no trailing
//! padding and leaves the header's options bytes zero.

use byteorder::{BigEndian, LittleEndian};
use serde::de::DeserializeOwned;
use serde::Serialize;

/// Encapsulation header of little-endian plain CDR (`CDR_LE`), what ROS 2 sends.
pub const CDR_LE_HEADER: [u8; 4] = [0x00, 0x01, 0x00, 0x00];

/// Representation identifier of big-endian plain CDR (`CDR_BE`).
const CDR_BE_ID: [u8; 2] = [0x00, 0x00];
/// Representation identifier of little-endian plain CDR (`CDR_LE`).
const CDR_LE_ID: [u8; 2] = [0x00, 0x01];

/// Bytes a peer may append after the body to pad the payload to a multiple of 4 (Fast DDS
/// does, and says so in the options bytes); more than that is an error.
const MAX_TRAILING_PADDING: usize = 3;

/// Why CDR encoding or decoding failed.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum CdrError {
    /// The payload is shorter than the encapsulation header.
    #[error("CDR payload of {len} bytes has no 4-byte encapsulation header")]
    MissingHeader {
        /// Length of the payload.
        len: usize,
    },
    /// The representation identifier is not plain CDR (e.g. XCDR2 or a parameter list).
    #[error("unsupported CDR representation identifier {:02x} {:02x} (plain CDR only)", id[0], id[1])]
    UnsupportedRepresentation {
        /// The two identifier bytes.
        id: [u8; 2],
    },
    /// The body does not hold a valid value of the type (truncated, bad bool, bad UTF-8, …).
    #[error("cannot decode {type_name} from CDR: {source}")]
    Decode {
        /// Rust type being decoded.
        type_name: &'static str,
        /// What the CDR reader found.
        #[source]
        source: cdr_encoding::Error,
    },
    /// The body decoded but more bytes follow than padding can explain.
    #[error("{extra} bytes left after decoding {type_name} from CDR")]
    TrailingBytes {
        /// Rust type decoded.
        type_name: &'static str,
        /// Bytes left over.
        extra: usize,
    },
    /// The value cannot be written as CDR.
    #[error("cannot encode {type_name} as CDR: {source}")]
    Encode {
        /// Rust type being encoded.
        type_name: &'static str,
        /// What the CDR writer reported.
        #[source]
        source: cdr_encoding::Error,
    },
}

/// Serializes `value` as a ROS 2 payload: `00 01 00 00` then the little-endian CDR body.
pub fn to_vec<T: Serialize>(value: &T) -> Result<Vec<u8>, CdrError> {
    let mut out = CDR_LE_HEADER.to_vec();
    cdr_encoding::to_writer::<T, LittleEndian, _>(&mut out, value).map_err(|source| {
        CdrError::Encode {
            type_name: std::any::type_name::<T>(),
            source,
        }
    })?;
    Ok(out)
}

/// Serializes `value` as a bare little-endian CDR body, without the encapsulation header
/// (what RustDDS' serializer adapter hands to its writer).
pub fn to_body<T: Serialize>(value: &T) -> Result<Vec<u8>, CdrError> {
    cdr_encoding::to_vec::<T, LittleEndian>(value).map_err(|source| CdrError::Encode {
        type_name: std::any::type_name::<T>(),
        source,
    })
}

/// Decodes a ROS 2 payload (encapsulation header, little- or big-endian plain CDR body).
///
/// Up to 3 trailing padding bytes are accepted; anything else that is not exactly one value
/// of `T` is an error, never a panic.
pub fn from_slice<T: DeserializeOwned>(bytes: &[u8]) -> Result<T, CdrError> {
    let Some((header, body)) = bytes.split_first_chunk::<4>() else {
        return Err(CdrError::MissingHeader { len: bytes.len() });
    };
    let id = [header[0], header[1]];
    let type_name = std::any::type_name::<T>();
    let decoded = match id {
        CDR_LE_ID => cdr_encoding::from_bytes::<T, LittleEndian>(body),
        CDR_BE_ID => cdr_encoding::from_bytes::<T, BigEndian>(body),
        _ => return Err(CdrError::UnsupportedRepresentation { id }),
    };
    let (value, consumed) = decoded.map_err(|source| CdrError::Decode { type_name, source })?;
    let extra = body.len().saturating_sub(consumed);
    if extra > MAX_TRAILING_PADDING {
        return Err(CdrError::TrailingBytes { type_name, extra });
    }
    Ok(value)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::std_msgs::Header;
    use crate::Time;

    #[test]
    fn payload_is_header_then_body() {
        let h = Header::new(Time { sec: 1, nanosec: 2 }, "ab");
        let payload = to_vec(&h).unwrap();
        let body = to_body(&h).unwrap();
        assert_eq!(&payload[..4], &CDR_LE_HEADER);
        assert_eq!(&payload[4..], body.as_slice());
        // sec, nanosec, string length 3 (with NUL), "ab\0"; no trailing padding.
        assert_eq!(body, [1, 0, 0, 0, 2, 0, 0, 0, 3, 0, 0, 0, b'a', b'b', 0]);
        assert_eq!(from_slice::<Header>(&payload).unwrap(), h);
    }
}
