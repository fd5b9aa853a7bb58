//! `visualization_msgs` (Jazzy layout): Marker, MarkerArray and what Marker nests
//! (UVCoordinate, MeshFile; the texture is a [`CompressedImage`]). Humble's Marker has the
//! same wire layout (only the constant `ARROW_STRIP` is new in Jazzy).

use serde::{Deserialize, Serialize};

use crate::builtin_interfaces::Duration;
use crate::geometry_msgs::{Point, Pose, Vector3};
use crate::ros_type::ros_message;
use crate::sensor_msgs::CompressedImage;
use crate::std_msgs::{ColorRGBA, Header};

/// visualization_msgs/msg/UVCoordinate: a texture coordinate.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct UVCoordinate {
    /// u.
    pub u: f32,
    /// v.
    pub v: f32,
}
ros_message!(UVCoordinate, "visualization_msgs", "UVCoordinate");

/// visualization_msgs/msg/MeshFile: an embedded mesh.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct MeshFile {
    /// File name (its extension tells the format).
    pub filename: String,
    /// File contents (uint8[]).
    #[serde(with = "serde_bytes")]
    pub data: Vec<u8>,
}
ros_message!(MeshFile, "visualization_msgs", "MeshFile");

/// visualization_msgs/msg/Marker (Jazzy): one RViz shape.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct Marker {
    /// Time and frame.
    pub header: Header,
    /// Namespace; with `id` it names the marker.
    pub ns: String,
    /// Id within the namespace.
    pub id: i32,
    /// Shape ([`Marker::ARROW`], …).
    #[serde(rename = "type")]
    pub type_: i32,
    /// [`Marker::ADD`], [`Marker::DELETE`] or [`Marker::DELETEALL`].
    pub action: i32,
    /// Pose of the shape.
    pub pose: Pose,
    /// Size, m (1 is 1 m).
    pub scale: Vector3,
    /// Colour (alpha 0 is invisible).
    pub color: ColorRGBA,
    /// How long the marker lives; 0 is forever.
    pub lifetime: Duration,
    /// Re-transform into the frame every update.
    pub frame_locked: bool,
    /// Points of list and strip types.
    pub points: Vec<Point>,
    /// Per-point colours (empty or one per point).
    pub colors: Vec<ColorRGBA>,
    /// Texture URI.
    pub texture_resource: String,
    /// Embedded texture.
    pub texture: CompressedImage,
    /// Texture coordinates, one per point.
    pub uv_coordinates: Vec<UVCoordinate>,
    /// Text of TEXT_VIEW_FACING.
    pub text: String,
    /// Mesh URI of MESH_RESOURCE.
    pub mesh_resource: String,
    /// Embedded mesh.
    pub mesh_file: MeshFile,
    /// Use the mesh's own materials.
    pub mesh_use_embedded_materials: bool,
}
ros_message!(Marker, "visualization_msgs", "Marker");

impl Marker {
    /// Shape: arrow.
    pub const ARROW: i32 = 0;
    /// Shape: cube.
    pub const CUBE: i32 = 1;
    /// Shape: sphere.
    pub const SPHERE: i32 = 2;
    /// Shape: cylinder.
    pub const CYLINDER: i32 = 3;
    /// Shape: line strip through `points`.
    pub const LINE_STRIP: i32 = 4;
    /// Shape: a line per pair of `points`.
    pub const LINE_LIST: i32 = 5;
    /// Shape: a cube per point.
    pub const CUBE_LIST: i32 = 6;
    /// Shape: a sphere per point.
    pub const SPHERE_LIST: i32 = 7;
    /// Shape: points.
    pub const POINTS: i32 = 8;
    /// Shape: text facing the camera.
    pub const TEXT_VIEW_FACING: i32 = 9;
    /// Shape: mesh from `mesh_resource`.
    pub const MESH_RESOURCE: i32 = 10;
    /// Shape: a triangle per three `points`.
    pub const TRIANGLE_LIST: i32 = 11;
    /// Shape: arrow strip (new in Jazzy; Humble's RViz does not draw it).
    pub const ARROW_STRIP: i32 = 12;
    /// Action: add (or modify).
    pub const ADD: i32 = 0;
    /// Action: modify (same value as ADD).
    pub const MODIFY: i32 = 0;
    /// Action: delete this marker.
    pub const DELETE: i32 = 2;
    /// Action: delete all markers (of this namespace, in RViz 2).
    pub const DELETEALL: i32 = 3;

    /// An ADD marker of shape `type_`, `ns`/`id`, default pose; the caller sets the rest.
    pub fn added(header: Header, ns: &str, id: i32, type_: i32) -> Self {
        Self {
            header,
            ns: ns.into(),
            id,
            type_,
            action: Self::ADD,
            pose: Pose::default(),
            ..Self::default()
        }
    }

    /// DELETEALL for `ns`: sent first, so markers of the previous message vanish.
    pub fn delete_all(header: Header, ns: &str) -> Self {
        Self {
            header,
            ns: ns.into(),
            action: Self::DELETEALL,
            ..Self::default()
        }
    }
}

/// visualization_msgs/msg/MarkerArray.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct MarkerArray {
    /// The markers.
    pub markers: Vec<Marker>,
}
ros_message!(MarkerArray, "visualization_msgs", "MarkerArray");
