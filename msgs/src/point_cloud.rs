//! PointCloud2 ⇄ points.
//!
//! Reading looks every field up by name and honours its offset, datatype and the cloud's
//! `is_bigendian`, after checking the layout (`point_step`, `row_step`, `data.len()`), so a
//! cloud from any driver (fields in any order, padding, big endian) reads the same.
//! [`xyzi_cloud`] builds the `/cloud` layout of docs/interfaces.md: x, y, z, intensity as float32.

use crate::sensor_msgs::{PointCloud2, PointField};
use crate::std_msgs::Header;

/// One point of a cloud (in the cloud's frame, m; intensity in the driver's units).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct CloudPoint {
    /// x, m.
    pub x: f64,
    /// y, m.
    pub y: f64,
    /// z, m (0 when the cloud has no z field).
    pub z: f64,
    /// Intensity (0 when the cloud has no intensity field).
    pub intensity: f64,
}

/// Why a PointCloud2 cannot be read.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum PointCloudError {
    /// A required field is not in `fields`.
    #[error("point cloud has no field {name:?}")]
    MissingField {
        /// The field looked for.
        name: String,
    },
    /// A field's datatype is not one of PointField's constants 1..=8.
    #[error("field {name:?} has unknown datatype {datatype}")]
    UnknownDatatype {
        /// Field name.
        name: String,
        /// The datatype byte.
        datatype: u8,
    },
    /// A field's first element does not fit inside one point.
    #[error(
        "field {name:?} at offset {offset} ({size} bytes) does not fit in point_step {point_step}"
    )]
    FieldOutsidePoint {
        /// Field name.
        name: String,
        /// Its offset.
        offset: u32,
        /// Bytes of one element.
        size: u32,
        /// The cloud's point_step.
        point_step: u32,
    },
    /// `row_step` is smaller than `width * point_step`.
    #[error("row_step {row_step} < width {width} × point_step {point_step}")]
    RowStepTooSmall {
        /// The cloud's row_step.
        row_step: u32,
        /// The cloud's width.
        width: u32,
        /// The cloud's point_step.
        point_step: u32,
    },
    /// `data.len()` is not `row_step * height` (= `width*height*point_step` without padding).
    #[error("point cloud data has {actual} bytes, layout needs {expected}")]
    DataLength {
        /// Bytes the layout needs.
        expected: u64,
        /// Bytes present.
        actual: usize,
    },
}

/// Byte size of one element of a PointField datatype, `None` if unknown.
pub fn datatype_size(datatype: u8) -> Option<u32> {
    match datatype {
        PointField::INT8 | PointField::UINT8 => Some(1),
        PointField::INT16 | PointField::UINT16 => Some(2),
        PointField::INT32 | PointField::UINT32 | PointField::FLOAT32 => Some(4),
        PointField::FLOAT64 => Some(8),
        _ => None,
    }
}

/// A field located in a validated cloud: where element 0 is and how to read it.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct FieldLocation {
    /// Byte offset within a point.
    pub offset: usize,
    /// PointField datatype constant.
    pub datatype: u8,
}

/// A cloud whose layout has been checked; reads fields by name.
#[derive(Debug, Clone, Copy)]
pub struct CloudReader<'a> {
    cloud: &'a PointCloud2,
}

impl<'a> CloudReader<'a> {
    /// Checks the layout: `row_step ≥ width·point_step` and `data.len() == row_step·height`.
    pub fn new(cloud: &'a PointCloud2) -> Result<Self, PointCloudError> {
        let min_row = u64::from(cloud.width) * u64::from(cloud.point_step);
        if u64::from(cloud.row_step) < min_row {
            return Err(PointCloudError::RowStepTooSmall {
                row_step: cloud.row_step,
                width: cloud.width,
                point_step: cloud.point_step,
            });
        }
        let expected = u64::from(cloud.row_step) * u64::from(cloud.height);
        if u64::try_from(cloud.data.len()).ok() != Some(expected) {
            return Err(PointCloudError::DataLength {
                expected,
                actual: cloud.data.len(),
            });
        }
        Ok(Self { cloud })
    }

    /// Number of points (`width · height`).
    pub fn len(&self) -> usize {
        self.cloud.width as usize * self.cloud.height as usize
    }

    /// True when the cloud has no point.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Looks a field up by name and checks it fits in a point.
    pub fn field(&self, name: &str) -> Result<FieldLocation, PointCloudError> {
        let f = self
            .cloud
            .fields
            .iter()
            .find(|f| f.name == name)
            .ok_or_else(|| PointCloudError::MissingField {
                name: name.to_owned(),
            })?;
        let size = datatype_size(f.datatype).ok_or_else(|| PointCloudError::UnknownDatatype {
            name: name.to_owned(),
            datatype: f.datatype,
        })?;
        if u64::from(f.offset) + u64::from(size) > u64::from(self.cloud.point_step) {
            return Err(PointCloudError::FieldOutsidePoint {
                name: name.to_owned(),
                offset: f.offset,
                size,
                point_step: self.cloud.point_step,
            });
        }
        Ok(FieldLocation {
            offset: f.offset as usize,
            datatype: f.datatype,
        })
    }

    /// Like [`CloudReader::field`], `None` when the field is absent (other faults are errors).
    pub fn optional_field(&self, name: &str) -> Result<Option<FieldLocation>, PointCloudError> {
        match self.field(name) {
            Ok(f) => Ok(Some(f)),
            Err(PointCloudError::MissingField { .. }) => Ok(None),
            Err(e) => Err(e),
        }
    }

    /// Value of `field` at point `index` (row-major), as f64; `None` past the end.
    pub fn value(&self, field: FieldLocation, index: usize) -> Option<f64> {
        let width = self.cloud.width as usize;
        if width == 0 || index >= self.len() {
            return None;
        }
        let (row, col) = (index / width, index % width);
        let start = row * self.cloud.row_step as usize
            + col * self.cloud.point_step as usize
            + field.offset;
        let size = datatype_size(field.datatype)? as usize;
        let bytes = self.cloud.data.get(start..start + size)?;
        Some(decode(bytes, field.datatype, self.cloud.is_bigendian))
    }

    /// Every point's value of the named field.
    pub fn field_values(&self, name: &str) -> Result<Vec<f64>, PointCloudError> {
        let f = self.field(name)?;
        Ok((0..self.len()).filter_map(|i| self.value(f, i)).collect())
    }
}

/// Decodes the element at the start of `bytes`; NaN when `bytes` is too short.
fn decode(bytes: &[u8], datatype: u8, big_endian: bool) -> f64 {
    macro_rules! num {
        ($t:ty, $n:literal) => {{
            let Some(a) = bytes.first_chunk::<$n>().copied() else {
                return f64::NAN;
            };
            f64::from(if big_endian {
                <$t>::from_be_bytes(a)
            } else {
                <$t>::from_le_bytes(a)
            })
        }};
    }
    match datatype {
        PointField::INT8 => num!(i8, 1),
        PointField::UINT8 => num!(u8, 1),
        PointField::INT16 => num!(i16, 2),
        PointField::UINT16 => num!(u16, 2),
        PointField::INT32 => num!(i32, 4),
        PointField::UINT32 => num!(u32, 4),
        PointField::FLOAT32 => num!(f32, 4),
        PointField::FLOAT64 => num!(f64, 8),
        _ => f64::NAN,
    }
}

/// Reads every point: `x` and `y` are required, `z` and `intensity` default to 0.
pub fn read_points(cloud: &PointCloud2) -> Result<Vec<CloudPoint>, PointCloudError> {
    let r = CloudReader::new(cloud)?;
    let fx = r.field("x")?;
    let fy = r.field("y")?;
    let fz = r.optional_field("z")?;
    let fi = r.optional_field("intensity")?;
    let be = cloud.is_bigendian;
    let (row_step, point_step) = (cloud.row_step as usize, cloud.point_step as usize);
    let mut out = Vec::with_capacity(r.len());
    for row in 0..cloud.height as usize {
        for col in 0..cloud.width as usize {
            // In bounds: the layout and every field were checked against data.len().
            let base = row * row_step + col * point_step;
            let get = |f: FieldLocation| {
                cloud
                    .data
                    .get(base + f.offset..)
                    .map_or(f64::NAN, |b| decode(b, f.datatype, be))
            };
            out.push(CloudPoint {
                x: get(fx),
                y: get(fy),
                z: fz.map_or(0.0, get),
                intensity: fi.map_or(0.0, get),
            });
        }
    }
    Ok(out)
}

/// Builds the standard `/cloud` layout: an unordered (height 1), little-endian cloud of
/// float32 fields x@0, y@4, z@8, intensity@12 (point_step 16). `is_dense` is true when every
/// coordinate is finite.
pub fn xyzi_cloud(header: Header, points: &[CloudPoint]) -> PointCloud2 {
    const STEP: u32 = 16;
    let mut data = Vec::with_capacity(points.len() * STEP as usize);
    for p in points {
        for v in [p.x, p.y, p.z, p.intensity] {
            data.extend_from_slice(&(v as f32).to_le_bytes());
        }
    }
    let width = u32::try_from(points.len()).unwrap_or(u32::MAX);
    PointCloud2 {
        header,
        height: 1,
        width,
        fields: vec![
            PointField::new("x", 0, PointField::FLOAT32, 1),
            PointField::new("y", 4, PointField::FLOAT32, 1),
            PointField::new("z", 8, PointField::FLOAT32, 1),
            PointField::new("intensity", 12, PointField::FLOAT32, 1),
        ],
        is_bigendian: false,
        point_step: STEP,
        row_step: STEP.saturating_mul(width),
        data,
        is_dense: points
            .iter()
            .all(|p| p.x.is_finite() && p.y.is_finite() && p.z.is_finite()),
    }
}
