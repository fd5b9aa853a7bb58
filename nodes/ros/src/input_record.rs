//! Input records: every input of a node core as the node handled it, so that a recorded run
//! can be fed again to the same core and give the same outputs (`launch_scripts/replay`).
//!
//! A node with `record_inputs: true` publishes one `folla_msgs/msg/InputRecord` on
//! `~/inputs` per input it hands its core, in the order it handled them, stamped with the
//! node clock at that moment: the messages of its subscriptions (as CDR, exactly as
//! received), its timer ticks, service requests and replies. The first record of a run of the
//! node is its parameters (JSON), so a recording alone is enough to rebuild the core. The
//! order matters — a core's outputs depend on whether `/odom` came before or after a tick —
//! and only the node itself knows it, which is why the node records, not the recorder.
//!
//! Each node's input enum implements [`RecordedInput`] (in its library, next to the core).

use folla_msgs::folla_msgs::InputRecord;
use folla_msgs::{cdr, RosMessage, Time};
use serde::de::DeserializeOwned;
use serde::Serialize;

/// The `input` of the parameters record that opens each run of a node.
pub const PARAMETERS: &str = "~parameters";
/// The `input` of a timer tick (no data).
pub const TICK: &str = "tick";
/// The `type` of the parameters record's data.
pub const PARAMETERS_TYPE: &str = "application/json";
/// The `type` of a plain-text payload (a failed service call's reason).
pub const TEXT_TYPE: &str = "text/plain";

/// Why a record could not be made or read back.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum RecordError {
    /// The record names an input this core does not have.
    #[error("unknown input `{input}` (type `{type_name}`)")]
    UnknownInput { input: String, type_name: String },
    /// The data does not decode as its type.
    #[error("input `{input}`: data does not decode as `{type_name}`: {reason}")]
    Decode {
        input: String,
        type_name: String,
        reason: String,
    },
    /// A message could not be encoded (never for our message types).
    #[error("input `{input}`: cannot encode: {reason}")]
    Encode { input: String, reason: String },
    /// Records are missing between two sequence numbers.
    #[error("input records lost: seq {after} is followed by {next}")]
    Gap { after: u64, next: u64 },
    /// Records before any parameters record.
    #[error("input records before the node's parameters record (seq {seq})")]
    NoParameters { seq: u64 },
}

/// What one input is, without its time and sequence number.
#[derive(Debug, Clone, PartialEq)]
pub struct Payload {
    /// A topic (`"/odom"`), [`TICK`], a service (`"/replan"`), …
    pub input: String,
    /// The ROS 2 type of `data`, or [`TEXT_TYPE`], or empty.
    pub type_name: String,
    /// The service call this belongs to, else 0.
    pub call_id: u64,
    pub data: Vec<u8>,
}

impl Payload {
    /// A message received on `input`, as CDR.
    pub fn message<M: RosMessage>(input: &str, msg: &M) -> Result<Self, RecordError> {
        Self::typed(input, &M::ros_type_name(), 0, msg)
    }

    /// A service request or reply of call `call_id`, as CDR of `type_name`.
    pub fn call<M: Serialize>(
        input: &str,
        type_name: &str,
        call_id: u64,
        msg: &M,
    ) -> Result<Self, RecordError> {
        Self::typed(input, type_name, call_id, msg)
    }

    fn typed<M: Serialize>(
        input: &str,
        type_name: &str,
        call_id: u64,
        msg: &M,
    ) -> Result<Self, RecordError> {
        let data = cdr::to_vec(msg).map_err(|e| RecordError::Encode {
            input: input.to_string(),
            reason: e.to_string(),
        })?;
        Ok(Self {
            input: input.to_string(),
            type_name: type_name.to_string(),
            call_id,
            data,
        })
    }

    /// An input without data (a tick).
    pub fn bare(input: &str) -> Self {
        Self {
            input: input.to_string(),
            type_name: String::new(),
            call_id: 0,
            data: Vec::new(),
        }
    }

    /// A text payload of call `call_id` (a service call that failed, and why).
    pub fn text(input: &str, call_id: u64, text: &str) -> Self {
        Self {
            input: input.to_string(),
            type_name: TEXT_TYPE.to_string(),
            call_id,
            data: text.as_bytes().to_vec(),
        }
    }

    /// The data decoded as `M`.
    pub fn decode<M: DeserializeOwned>(&self) -> Result<M, RecordError> {
        cdr::from_slice(&self.data).map_err(|e| RecordError::Decode {
            input: self.input.clone(),
            type_name: self.type_name.clone(),
            reason: e.to_string(),
        })
    }

    /// The data as text ([`TEXT_TYPE`]).
    pub fn decode_text(&self) -> Result<String, RecordError> {
        String::from_utf8(self.data.clone()).map_err(|e| RecordError::Decode {
            input: self.input.clone(),
            type_name: self.type_name.clone(),
            reason: e.to_string(),
        })
    }

    /// The error for a payload a core does not know.
    pub fn unknown(&self) -> RecordError {
        RecordError::UnknownInput {
            input: self.input.clone(),
            type_name: self.type_name.clone(),
        }
    }
}

/// A node core's input type: every input can be written as a record and read back to an
/// equal value.
pub trait RecordedInput: Sized {
    /// The record body of this input.
    fn payload(&self) -> Result<Payload, RecordError>;
    /// The input a record body describes.
    fn from_payload(p: &Payload) -> Result<Self, RecordError>;
}

/// Numbers and stamps a node's input records (one per run of the node).
#[derive(Debug, Default)]
pub struct InputRecorder {
    seq: u64,
}

impl InputRecorder {
    /// The record opening the run: the node's parameters as JSON.
    pub fn parameters<P: Serialize>(
        &mut self,
        now: Option<Time>,
        params: &P,
    ) -> Result<InputRecord, RecordError> {
        let data = serde_json::to_vec(params).map_err(|e| RecordError::Encode {
            input: PARAMETERS.to_string(),
            reason: e.to_string(),
        })?;
        let payload = Payload {
            input: PARAMETERS.to_string(),
            type_name: PARAMETERS_TYPE.to_string(),
            call_id: 0,
            data,
        };
        Ok(self.record(now, payload))
    }

    /// The next record.
    pub fn record(&mut self, now: Option<Time>, payload: Payload) -> InputRecord {
        let seq = self.seq;
        self.seq += 1;
        InputRecord {
            received: now.unwrap_or_default(),
            has_time: now.is_some(),
            seq,
            input: payload.input,
            type_name: payload.type_name,
            call_id: payload.call_id,
            data: payload.data,
        }
    }
}

/// One run of a node read back from its records: the parameters, then each input with the
/// node clock at which it was handled.
#[derive(Debug, Clone, PartialEq)]
pub struct RecordedRun {
    /// The parameters record's JSON.
    pub parameters: Vec<u8>,
    pub inputs: Vec<(Option<Time>, Payload)>,
}

impl RecordedRun {
    /// The parameters as the node's parameter struct.
    pub fn parameters_as<P: DeserializeOwned>(&self) -> Result<P, RecordError> {
        serde_json::from_slice(&self.parameters).map_err(|e| RecordError::Decode {
            input: PARAMETERS.to_string(),
            type_name: PARAMETERS_TYPE.to_string(),
            reason: e.to_string(),
        })
    }
}

/// Splits a node's records (in recording order) into its runs: a new run starts at each
/// parameters record (a restarted node counts again from seq 0). A gap in the sequence
/// numbers, or records before the first parameters record, is an error: a replay from an
/// incomplete recording would prove nothing.
pub fn split_runs(
    records: impl IntoIterator<Item = InputRecord>,
) -> Result<Vec<RecordedRun>, RecordError> {
    let mut runs: Vec<RecordedRun> = Vec::new();
    let mut last_seq: Option<u64> = None;
    for r in records {
        if r.input == PARAMETERS && r.seq == 0 {
            runs.push(RecordedRun {
                parameters: r.data,
                inputs: Vec::new(),
            });
            last_seq = Some(0);
            continue;
        }
        let (Some(run), Some(after)) = (runs.last_mut(), last_seq) else {
            return Err(RecordError::NoParameters { seq: r.seq });
        };
        if r.seq != after + 1 {
            return Err(RecordError::Gap { after, next: r.seq });
        }
        last_seq = Some(r.seq);
        let now = r.has_time.then_some(r.received);
        run.inputs.push((
            now,
            Payload {
                input: r.input,
                type_name: r.type_name,
                call_id: r.call_id,
                data: r.data,
            },
        ));
    }
    Ok(runs)
}

#[cfg(test)]
mod tests {
    use super::*;
    use folla_msgs::nav_msgs::Odometry;

    #[derive(Debug, Serialize, serde::Deserialize, PartialEq)]
    struct P {
        tau: f64,
        name: String,
    }

    #[test]
    fn records_split_into_runs_and_read_back() {
        let mut rec = InputRecorder::default();
        let params = P {
            tau: 0.1 + 0.2,
            name: "x".into(),
        };
        let mut odom = Odometry::default();
        odom.twist.twist.linear.x = 1.0 / 3.0;
        let mut all = vec![rec.parameters(None, &params).unwrap()];
        all.push(rec.record(None, Payload::message("/odom", &odom).unwrap()));
        all.push(rec.record(Some(Time::new(5, 1)), Payload::bare(TICK)));
        all.push(rec.record(
            Some(Time::new(5, 2)),
            Payload::text("/replan", 7, "timeout"),
        ));
        // A restarted node: a new run.
        let mut rec2 = InputRecorder::default();
        all.push(rec2.parameters(Some(Time::new(9, 0)), &params).unwrap());
        all.push(rec2.record(Some(Time::new(9, 5)), Payload::bare(TICK)));

        let runs = split_runs(all).unwrap();
        assert_eq!(runs.len(), 2);
        assert_eq!(runs[0].parameters_as::<P>().unwrap(), params);
        let (t0, p0) = &runs[0].inputs[0];
        assert_eq!(*t0, None);
        assert_eq!(p0.type_name, "nav_msgs/msg/Odometry");
        assert_eq!(p0.decode::<Odometry>().unwrap(), odom);
        assert_eq!(runs[0].inputs[1].0, Some(Time::new(5, 1)));
        let (_, p2) = &runs[0].inputs[2];
        assert_eq!(
            (p2.call_id, p2.decode_text().unwrap().as_str()),
            (7, "timeout")
        );
        assert_eq!(runs[1].inputs.len(), 1);
    }

    #[test]
    fn a_gap_or_a_missing_parameters_record_is_refused() {
        let mut rec = InputRecorder::default();
        let first = rec.parameters(None, &1.0).unwrap();
        let _lost = rec.record(None, Payload::bare(TICK));
        let third = rec.record(None, Payload::bare(TICK));
        assert_eq!(
            split_runs(vec![first, third.clone()]),
            Err(RecordError::Gap { after: 0, next: 2 })
        );
        assert_eq!(
            split_runs(vec![third]),
            Err(RecordError::NoParameters { seq: 2 })
        );
    }
}
