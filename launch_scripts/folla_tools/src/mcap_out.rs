//! [`McapRecorder`]: the MCAP half of the recorder, without DDS.
//!
//! One schema per message type (encoding `ros2msg`, data = the definition text from
//! [`crate::msgdefs`]), one channel per topic (message encoding `cdr`), all registered before
//! the first message so the channel ids follow the topic list's order. Messages go into
//! chunks (uncompressed: no C compression library in the build, and every MCAP reader
//! accepts it) with message indexes; [`McapRecorder::finish`] writes the summary section
//! (schemas, channels, statistics, chunk indexes) and the footer, which is what lets
//! Foxglove and `ros2 bag` seek in the file.

use std::collections::BTreeMap;
use std::io::{Seek, Write};

use thiserror::Error;

use crate::msgdefs;
use crate::topics::TopicSpec;

/// Schema encoding of ROS 2 `.msg` definitions (MCAP well-known encodings).
pub const SCHEMA_ENCODING: &str = "ros2msg";
/// Message encoding of ROS 2 CDR payloads.
pub const MESSAGE_ENCODING: &str = "cdr";
/// The MCAP profile rosbag2 writes and expects.
pub const PROFILE: &str = "ros2";

/// Why recording failed.
#[derive(Debug, Error)]
#[non_exhaustive]
pub enum RecordError {
    /// A topic's type has no known definition.
    #[error("no message definition for type `{ros_type}` (topic `{topic}`)")]
    UnknownType {
        /// The topic.
        topic: String,
        /// Its type.
        ros_type: String,
    },
    /// The same topic was given twice.
    #[error("topic `{0}` given twice")]
    DuplicateTopic(String),
    /// A message for a channel this recorder did not create.
    #[error("no channel {0}")]
    UnknownChannel(u16),
    /// The MCAP writer failed (usually an I/O error).
    #[error("MCAP: {0}")]
    Mcap(#[from] mcap::McapError),
}

/// A channel of an [`McapRecorder`] (an index into its topic list).
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
pub struct ChannelId(usize);

#[derive(Debug)]
struct Channel {
    topic: String,
    mcap_id: u16,
    sequence: u32,
    messages: u64,
    bytes: u64,
}

/// Messages and bytes written per topic, in channel order.
#[derive(Debug, Clone, PartialEq, Eq, Default)]
pub struct RecordCounts {
    /// `(topic, messages, payload bytes)` for every channel.
    pub topics: Vec<(String, u64, u64)>,
}

impl RecordCounts {
    /// Messages written on `topic` (0 for an unknown topic).
    pub fn messages(&self, topic: &str) -> u64 {
        self.topics
            .iter()
            .find(|(t, _, _)| t == topic)
            .map_or(0, |(_, n, _)| *n)
    }

    /// Messages written in all.
    pub fn total(&self) -> u64 {
        self.topics.iter().map(|(_, n, _)| n).sum()
    }
}

/// Writes ROS 2 messages into an MCAP file.
pub struct McapRecorder<W: Write + Seek> {
    writer: mcap::Writer<W>,
    channels: Vec<Channel>,
}

impl<W: Write + Seek> McapRecorder<W> {
    /// A recorder with one channel per topic of `topics`, in that order.
    pub fn new(w: W, topics: &[TopicSpec]) -> Result<Self, RecordError> {
        Self::with_channels(w, topics.iter().map(|s| (s.name, s.ros_type)))
    }

    /// A recorder with one channel per `(topic, ros type)` pair (e.g. remapped names).
    pub fn with_channels<'a, I, T>(w: W, channels: I) -> Result<Self, RecordError>
    where
        I: IntoIterator<Item = (T, &'a str)>,
        T: AsRef<str>,
    {
        let options = mcap::WriteOptions::new()
            .compression(None)
            .profile(PROFILE)
            .library(concat!("folla_record ", env!("CARGO_PKG_VERSION")));
        let mut writer = options.create(w)?;
        let mut out: Vec<Channel> = Vec::new();
        for (topic, ros_type) in channels {
            let topic = topic.as_ref();
            if out.iter().any(|c| c.topic == topic) {
                return Err(RecordError::DuplicateTopic(topic.to_string()));
            }
            let def = msgdefs::definition(ros_type).ok_or_else(|| RecordError::UnknownType {
                topic: topic.to_string(),
                ros_type: ros_type.to_string(),
            })?;
            // add_schema returns the same id for the same content: one schema per type.
            let schema = writer.add_schema(ros_type, SCHEMA_ENCODING, def.as_bytes())?;
            let mcap_id = writer.add_channel(schema, topic, MESSAGE_ENCODING, &BTreeMap::new())?;
            out.push(Channel {
                topic: topic.to_string(),
                mcap_id,
                sequence: 0,
                messages: 0,
                bytes: 0,
            });
        }
        Ok(Self {
            writer,
            channels: out,
        })
    }

    /// The channel of `topic`, if the recorder has one.
    pub fn channel(&self, topic: &str) -> Option<ChannelId> {
        self.channels
            .iter()
            .position(|c| c.topic == topic)
            .map(ChannelId)
    }

    /// The topic of a channel.
    pub fn topic(&self, ch: ChannelId) -> Option<&str> {
        self.channels.get(ch.0).map(|c| c.topic.as_str())
    }

    /// Writes one message: `data` is the CDR payload with its 4-byte encapsulation header,
    /// times in nanoseconds (`log_time` when it was received, `publish_time` the time it is
    /// about).
    pub fn write(
        &mut self,
        ch: ChannelId,
        log_time: u64,
        publish_time: u64,
        data: &[u8],
    ) -> Result<(), RecordError> {
        let c = self
            .channels
            .get_mut(ch.0)
            .ok_or(RecordError::UnknownChannel(ch.0 as u16))?;
        let header = mcap::records::MessageHeader {
            channel_id: c.mcap_id,
            sequence: c.sequence,
            log_time,
            publish_time,
        };
        self.writer.write_to_known_channel(&header, data)?;
        c.sequence = c.sequence.wrapping_add(1);
        c.messages += 1;
        c.bytes += data.len() as u64;
        Ok(())
    }

    /// Counts so far.
    pub fn counts(&self) -> RecordCounts {
        RecordCounts {
            topics: self
                .channels
                .iter()
                .map(|c| (c.topic.clone(), c.messages, c.bytes))
                .collect(),
        }
    }

    /// Writes the last chunk, the summary section (schemas, channels, statistics, indexes)
    /// and the footer; returns the counts.
    pub fn finish(mut self) -> Result<RecordCounts, RecordError> {
        self.writer.finish()?;
        Ok(self.counts())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::topics::CONTRACT_TOPICS;
    use folla_msgs::{geometry_msgs::Twist, std_msgs::Header, Time};

    fn recorded(topics: &[TopicSpec]) -> RecordCounts {
        let mut rec = McapRecorder::new(std::io::Cursor::new(Vec::new()), topics).unwrap();
        let cmd = rec.channel("/cmd_vel").unwrap();
        let bytes = folla_msgs::cdr::to_vec(&Twist::default()).unwrap();
        rec.write(cmd, 10, 7, &bytes).unwrap();
        rec.write(cmd, 20, 8, &bytes).unwrap();
        let h = folla_msgs::cdr::to_vec(&Header::new(Time::new(1, 0), "map")).unwrap();
        let odom = rec.channel("/odom").unwrap();
        rec.write(odom, 30, 9, &h).unwrap();
        assert!(rec.write(ChannelId(99), 0, 0, &h).is_err());
        let before = rec.counts();
        let after = rec.finish().unwrap();
        assert_eq!(before, after);
        after
    }

    #[test]
    fn counts_per_topic() {
        let c = recorded(CONTRACT_TOPICS);
        assert_eq!(c.messages("/cmd_vel"), 2);
        assert_eq!(c.messages("/odom"), 1);
        assert_eq!(c.messages("/scan_front"), 0);
        assert_eq!(c.messages("/nope"), 0);
        assert_eq!(c.total(), 3);
        assert_eq!(c.topics.len(), CONTRACT_TOPICS.len());
    }

    #[test]
    fn file_reads_back_with_schemas_channels_and_messages() {
        let mut buf = Vec::new();
        {
            let cur = std::io::Cursor::new(&mut buf);
            let mut rec = McapRecorder::new(cur, CONTRACT_TOPICS).unwrap();
            let cmd = rec.channel("/cmd_vel").unwrap();
            let payload = folla_msgs::cdr::to_vec(&Twist::default()).unwrap();
            for i in 0..3u64 {
                rec.write(cmd, 100 + i, 50 + i, &payload).unwrap();
            }
            rec.finish().unwrap();
        }
        let summary = mcap::Summary::read(&buf).unwrap().expect("summary section");
        let stats = summary.stats.expect("statistics");
        assert_eq!(stats.message_count, 3);
        assert_eq!(stats.channel_count as usize, CONTRACT_TOPICS.len());
        // 27 topics of 15 types (Twist, LaserScan, TFMessage and ObstacleArray twice,
        // DiagnosticArray three times, MarkerArray and InputRecord four times): one schema per
        // type.
        assert_eq!(CONTRACT_TOPICS.len(), 27);
        assert_eq!(stats.schema_count, 15);
        let mut n = 0;
        for m in mcap::MessageStream::new(&buf).unwrap() {
            let m = m.unwrap();
            assert_eq!(m.channel.topic, "/cmd_vel");
            assert_eq!(m.channel.message_encoding, "cdr");
            let s = m.channel.schema.as_ref().unwrap();
            assert_eq!(s.name, "geometry_msgs/msg/Twist");
            assert_eq!(s.encoding, "ros2msg");
            assert!(std::str::from_utf8(&s.data)
                .unwrap()
                .contains("Vector3 linear"));
            assert_eq!(m.sequence, n);
            assert_eq!(m.log_time, 100 + u64::from(n));
            assert_eq!(m.publish_time, 50 + u64::from(n));
            let back: Twist = folla_msgs::cdr::from_slice(&m.data).unwrap();
            assert_eq!(back, Twist::default());
            n += 1;
        }
        assert_eq!(n, 3);
    }

    #[test]
    fn unknown_type_and_duplicate_topic_are_refused() {
        let e = McapRecorder::with_channels(
            std::io::Cursor::new(Vec::new()),
            [("/x", "std_msgs/msg/Nope")],
        )
        .err()
        .unwrap();
        assert!(e.to_string().contains("std_msgs/msg/Nope"), "{e}");
        let e = McapRecorder::with_channels(
            std::io::Cursor::new(Vec::new()),
            [
                ("/a", "geometry_msgs/msg/Twist"),
                ("/a", "geometry_msgs/msg/Twist"),
            ],
        )
        .err()
        .unwrap();
        assert!(matches!(e, RecordError::DuplicateTopic(_)), "{e}");
    }
}
