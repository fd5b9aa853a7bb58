//! Random, truncated and corrupted payloads fed to every decoder: errors, never panics.

mod common;

use common::{all_fixtures, read_fixture};
use folla_msgs::cdr::{self, CdrError};
use proptest::prelude::*;
use serde::de::DeserializeOwned;

/// Decodes `bytes` as every type; returns how many decoders accepted them.
fn decode_as_every_type(bytes: &[u8]) -> usize {
    let mut accepted = 0;
    macro_rules! one {
        ($ros:literal, $ty:ty) => {
            if cdr::from_slice::<$ty>(bytes).is_ok() {
                accepted += 1;
            }
        };
    }
    for_each_type!(one);
    accepted
}

/// Decodes `bytes` as the type named in the fixture file name `name`.
fn decode_as_fixture_type(name: &str, bytes: &[u8]) -> Result<(), CdrError> {
    fn go<T: DeserializeOwned>(b: &[u8]) -> Result<(), CdrError> {
        cdr::from_slice::<T>(b).map(|_| ())
    }
    let mut result = None;
    macro_rules! one {
        ($ros:literal, $ty:ty) => {
            let prefix = common::fixture_name($ros, "").replace(".cdr", "");
            if result.is_none() && name.starts_with(&prefix) {
                result = Some(go::<$ty>(bytes));
            }
        };
    }
    for_each_type!(one);
    result.unwrap_or_else(|| panic!("no type for fixture {name}"))
}

fn header_then(body: Vec<u8>) -> Vec<u8> {
    let mut v = vec![0x00, 0x01, 0x00, 0x00];
    v.extend(body);
    v
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 2000, ..ProptestConfig::default() })]

    /// Arbitrary bytes after a valid CDR_LE header (so decoders go deep), and fully
    /// arbitrary bytes.
    #[test]
    fn random_payloads_never_panic(body in proptest::collection::vec(any::<u8>(), 0..600),
                                   raw in proptest::collection::vec(any::<u8>(), 0..64)) {
        decode_as_every_type(&header_then(body));
        decode_as_every_type(&raw);
    }

    /// Valid fixtures with a few bytes overwritten.
    #[test]
    fn corrupted_fixtures_never_panic(pick in any::<prop::sample::Index>(),
                                      edits in proptest::collection::vec((any::<prop::sample::Index>(), any::<u8>()), 1..6)) {
        let names = all_fixtures();
        let name = &names[pick.index(names.len())];
        let mut bytes = read_fixture(name);
        for (at, value) in edits {
            let i = at.index(bytes.len());
            bytes[i] = value;
        }
        let _ = decode_as_fixture_type(name, &bytes);
    }
}

#[test]
fn every_truncation_of_every_fixture_is_an_error() {
    let mut checked = 0;
    for name in all_fixtures() {
        let bytes = read_fixture(&name);
        // All short prefixes, the last 64, and about 200 evenly spaced in between.
        let n = bytes.len();
        let step = (n / 200).max(1);
        let lens = (0..n.min(64))
            .chain((0..n).step_by(step))
            .chain(n.saturating_sub(64)..n);
        for len in lens {
            let r = decode_as_fixture_type(&name, &bytes[..len]);
            assert!(r.is_err(), "{name} truncated to {len} of {n} bytes decoded");
            checked += 1;
        }
        assert!(
            decode_as_fixture_type(&name, &bytes).is_ok(),
            "{name} itself must decode"
        );
    }
    assert!(checked > 10_000, "only {checked} truncations checked");
}

#[test]
fn header_faults_are_typed_errors() {
    use folla_msgs::Time;
    assert!(matches!(
        cdr::from_slice::<Time>(&[0, 1, 0]),
        Err(CdrError::MissingHeader { len: 3 })
    ));
    let xcdr2 = [0x00, 0x07, 0, 0, 1, 0, 0, 0, 2, 0, 0, 0];
    assert!(matches!(
        cdr::from_slice::<Time>(&xcdr2),
        Err(CdrError::UnsupportedRepresentation { id: [0x00, 0x07] })
    ));
    let ok = [0x00, 0x01, 0, 0, 1, 0, 0, 0, 2, 0, 0, 0];
    assert_eq!(
        cdr::from_slice::<Time>(&ok).unwrap(),
        Time { sec: 1, nanosec: 2 }
    );
    // Up to 3 bytes of trailing padding are accepted, 4 are not.
    let mut padded = ok.to_vec();
    padded.extend([0, 0, 0]);
    assert!(cdr::from_slice::<Time>(&padded).is_ok());
    padded.push(0);
    assert!(matches!(
        cdr::from_slice::<Time>(&padded),
        Err(CdrError::TrailingBytes { extra: 4, .. })
    ));
    // Big-endian CDR is read too.
    let be = [0x00, 0x00, 0, 0, 0, 0, 0, 1, 0, 0, 0, 2];
    assert_eq!(
        cdr::from_slice::<Time>(&be).unwrap(),
        Time { sec: 1, nanosec: 2 }
    );
}

#[test]
fn huge_length_prefixes_fail_without_allocating_them() {
    use folla_msgs::sensor_msgs::{LaserScan, PointCloud2};
    // A LaserScan whose ranges sequence claims u32::MAX floats.
    let mut scan = cdr::to_vec(&LaserScan::default()).unwrap();
    let at = scan.len() - 8; // ranges length, then intensities length
    scan[at..at + 4].copy_from_slice(&u32::MAX.to_le_bytes());
    assert!(matches!(
        cdr::from_slice::<LaserScan>(&scan),
        Err(CdrError::Decode { .. })
    ));
    // A PointCloud2 whose data claims u32::MAX bytes.
    let cloud = PointCloud2 {
        data: vec![1, 2, 3],
        ..PointCloud2::default()
    };
    let mut bytes = cdr::to_vec(&cloud).unwrap();
    let at = bytes.len() - 1 - 3 - 4; // is_dense, 3 data bytes, data length
    assert_eq!(&bytes[at..at + 4], &3u32.to_le_bytes());
    bytes[at..at + 4].copy_from_slice(&u32::MAX.to_le_bytes());
    assert!(matches!(
        cdr::from_slice::<PointCloud2>(&bytes),
        Err(CdrError::Decode { .. })
    ));
    // A bool that is neither 0 nor 1.
    bytes[at..at + 4].copy_from_slice(&3u32.to_le_bytes());
    let last = bytes.len() - 1;
    bytes[last] = 2;
    assert!(matches!(
        cdr::from_slice::<PointCloud2>(&bytes),
        Err(CdrError::Decode { .. })
    ));
}
