//! What every node binary does around its sans-IO core, written once: subscriptions as
//! streams of the core's input type, and the input records on `~/inputs`.
//!
//! A binary's loop is: take the next input (a message, a timer tick, a service request or
//! reply), read the node clock, record the input ([`InputLog::record`]), hand it to the core,
//! publish what the core returns. Nothing else: every decision is the core's.

use crate::core::NodeCore;
use crate::input_record::{InputRecorder, RecordedInput};
use crate::runtime::{NodeRuntime, RosError};
use crate::Clock;
use crate::{qos, Throttle};
use folla_msgs::folla_msgs::InputRecord;
use folla_msgs::{RosMessage, Time};
use futures::stream::{LocalBoxStream, StreamExt};
use ros2_client::qos::QosProfile;
use ros2_client::Publisher;
use serde::Serialize;
use std::time::Duration;

/// One item of a node's merged input streams.
#[derive(Debug)]
pub enum Received<I> {
    Input(I),
    /// A sample that could not be read (a deserialisation failure: a truncated message), and
    /// the topic it came on.
    Error {
        topic: String,
        error: String,
    },
}

impl<P> NodeRuntime<P> {
    /// A subscription to `M` on `topic` as a stream of the core's inputs (`wrap` makes one
    /// from a message). The stream owns the subscription.
    pub fn input_stream<M, I>(
        &mut self,
        topic: &str,
        qos: QosProfile,
        wrap: impl Fn(M) -> I + 'static,
    ) -> Result<LocalBoxStream<'static, Received<I>>, RosError>
    where
        M: RosMessage + 'static,
        I: 'static,
    {
        let sub = self.subscription::<M>(topic, qos)?;
        let topic = topic.to_string();
        let stream = futures::stream::unfold(sub, |sub| async move {
            let r = sub.async_take().await;
            Some((r, sub))
        })
        .map(move |r| match r {
            Ok((msg, _)) => Received::Input(wrap(msg)),
            Err(e) => Received::Error {
                topic: topic.clone(),
                error: e.to_string(),
            },
        });
        Ok(stream.boxed_local())
    }

    /// The node's input log: records on `~/inputs` when `enabled` (the `record_inputs`
    /// parameter), opened by the parameters record; a no-op otherwise.
    pub fn input_log<S: Serialize>(
        &mut self,
        enabled: bool,
        params: &S,
    ) -> Result<InputLog, RosError> {
        if !enabled {
            return Ok(InputLog { sink: None });
        }
        let publisher = self.publisher::<InputRecord>("~/inputs", qos::input_log())?;
        let mut recorder = InputRecorder::default();
        let first = recorder
            .parameters(self.clock().now_opt(), params)
            .map_err(|e| RosError::Runtime(e.to_string()))?;
        let log = InputLog {
            sink: Some(Sink {
                publisher,
                recorder,
                throttle: Throttle::new(Duration::from_secs(5)),
            }),
        };
        log.publish(first);
        Ok(log)
    }
}

struct Sink {
    publisher: Publisher<InputRecord>,
    recorder: InputRecorder,
    throttle: Throttle,
}

/// Publishes a node's input records (see [`crate::input_record`]).
pub struct InputLog {
    sink: Option<Sink>,
}

impl InputLog {
    /// One turn of a binary's loop: reads the node clock, records the input and hands it to
    /// the core at that time; returns what the core outputs.
    pub fn handle<C: NodeCore>(
        &mut self,
        core: &mut C,
        clock: &Clock,
        input: C::Input,
    ) -> Vec<C::Output> {
        let now = clock.now_opt();
        self.record(now, &input);
        core.handle(now, input)
    }

    /// Records `input`, handled at node time `now`.
    pub fn record<I: RecordedInput>(&mut self, now: Option<Time>, input: &I) {
        let Some(sink) = self.sink.as_mut() else {
            return;
        };
        match input.payload() {
            Ok(p) => {
                let r = sink.recorder.record(now, p);
                self.publish(r);
            }
            Err(e) => crate::warn_throttled!(sink.throttle, "encode", "~/inputs: {e}"),
        }
    }

    fn publish(&self, r: InputRecord) {
        if let Some(sink) = &self.sink {
            if let Err(e) = sink.publisher.publish(r) {
                crate::warn_throttled!(sink.throttle, "publish", "~/inputs: {e:?}");
            }
        }
    }
}
