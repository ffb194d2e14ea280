//! ROS 2 bags: `sensor_msgs/msg/JointState` messages of one topic from an MCAP file (the
//! `mcap` crate's streaming reader, so memory stays flat in the bag's size), decoded from CDR
//! ([`joint_state`]), joints matched by name to the arm's, as the rows of a log: the reader's
//! time ordering, grid, gaps and derived velocities then apply as to any log.

pub mod joint_state;

use std::collections::HashMap;
use std::io::Read;
use std::path::{Path, PathBuf};

use mcap::records::Record;
use mcap::sans_io::linear_reader::{LinearReadEvent, LinearReader};
use nalgebra::SVector;

use super::error::LogError;
use super::layout::{BagTime, ColumnMap, Effort};
use super::raw::Raw;

/// The first bytes of every MCAP file.
pub const MCAP_MAGIC: &[u8] = b"\x89MCAP0\r\n";

/// The message type read, as ROS 2 names it in a bag's schema.
pub const JOINT_STATE: &str = "sensor_msgs/msg/JointState";

/// The `N` joints' rows of one topic of a bag.
pub(super) struct BagRows<const N: usize> {
    file: PathBuf,
    source: Box<dyn Read + Send>,
    reader: LinearReader,
    /// Schema id → name.
    schemas: HashMap<u16, String>,
    /// Channel id → topic, schema id, message encoding.
    channels: HashMap<u16, (String, u16, String)>,
    topic: String,
    time: BagTime,
    joints: [String; N],
    /// The message's index of each arm joint, for the last name list seen.
    order: Option<(Vec<String>, [usize; N])>,
    has_qd: Option<bool>,
    /// The arm's channel correction with the file's units folded in.
    correction: crate::log::ChannelCorrection<N>,
    /// Messages of the topic read so far.
    messages: u64,
    /// Why the bag ended early, if it did: a recording cut short (the recorder killed) ends
    /// inside a record, and what was read before is still replayed, with this reported.
    pub(super) truncated: Option<String>,
}

impl<const N: usize> BagRows<N> {
    /// Opens the bag at `path` (`source` already reading it from its start) with `map`'s bag
    /// layout: topic, time source, the arm's joint names, and its effort and unit settings.
    pub(super) fn open(
        path: &Path,
        source: Box<dyn Read + Send>,
        map: &ColumnMap<N>,
    ) -> Result<Self, LogError> {
        let file = path.to_path_buf();
        let bag = |message: String| LogError::Bag {
            file: path.to_path_buf(),
            message,
        };
        let joints: [String; N] = map.bag.joints.clone().try_into().map_err(|v: Vec<String>| {
            bag(format!(
                "a bag's joints are matched by name, and the arm names {} joint(s), not {N} (give --urdf or a built-in --robot)",
                v.len()
            ))
        })?;
        let effort_gain = match &map.effort {
            Effort::Torque(_) => SVector::repeat(1.0),
            Effort::Current { motor, .. } => {
                motor.validate().map_err(|e| LogError::MotorModel {
                    file: file.clone(),
                    message: e.to_string(),
                })?;
                motor.torque_per_amp()
            }
        };
        Ok(Self {
            file,
            source,
            reader: LinearReader::new(),
            schemas: HashMap::new(),
            channels: HashMap::new(),
            topic: map.bag.topic.clone(),
            time: map.bag.time,
            joints,
            order: None,
            has_qd: None,
            correction: crate::log::ChannelCorrection::of(map)
                .encoded(map.angle_unit.to_rad(), &effort_gain),
            messages: 0,
            truncated: None,
        })
    }

    fn error(&self, message: String) -> LogError {
        LogError::Bag {
            file: self.file.clone(),
            message,
        }
    }

    /// The next message of the topic as a row, `None` at the end of the bag.
    pub(super) fn next_row(&mut self) -> Result<Option<Raw<N>>, LogError> {
        loop {
            let event = match self.reader.next_event() {
                None => return self.end(),
                // A recording cut short: the messages before the cut are the log.
                Some(Err(mcap::McapError::UnexpectedEof)) if self.messages > 0 => {
                    self.truncated = Some(format!(
                        "the bag ends inside a record after {} message(s) on `{}` (a recording cut short): those are replayed",
                        self.messages, self.topic
                    ));
                    return Ok(None);
                }
                Some(e) => e.map_err(|e| LogError::Bag {
                    file: self.file.clone(),
                    message: format!("not a readable MCAP file: {e}"),
                })?,
            };
            let (opcode, data) = match event {
                LinearReadEvent::ReadRequest(n) => {
                    let buf = self.reader.insert(n);
                    let k = loop {
                        match self.source.read(buf) {
                            Ok(k) => break k,
                            Err(e) if e.kind() == std::io::ErrorKind::Interrupted => {}
                            Err(source) => {
                                return Err(LogError::Io {
                                    file: self.file.clone(),
                                    source,
                                })
                            }
                        }
                    };
                    self.reader.notify_read(k);
                    continue;
                }
                LinearReadEvent::Record { opcode, data } => (opcode, data),
            };
            let record = mcap::parse_record(opcode, data).map_err(|e| LogError::Bag {
                file: self.file.clone(),
                message: format!("a malformed MCAP record: {e}"),
            })?;
            let message = match record {
                Record::Schema { header, .. } => {
                    self.schemas.insert(header.id, header.name);
                    continue;
                }
                Record::Channel(c) => {
                    self.channels
                        .insert(c.id, (c.topic, c.schema_id, c.message_encoding));
                    continue;
                }
                Record::Message { header, data } => {
                    match self.channels.get(&header.channel_id) {
                        Some((topic, _, _)) if *topic == self.topic => {}
                        _ => continue,
                    }
                    // Owned (a few hundred bytes) so that the reader's buffer is free again.
                    (header.channel_id, header.log_time, data.into_owned())
                }
                _ => continue,
            };
            let (channel, log_time, data) = message;
            let js = self.decode(channel, &data)?;
            self.messages += 1;
            return self.row(log_time, js).map(Some);
        }
    }

    fn decode(&self, channel: u16, data: &[u8]) -> Result<joint_state::JointState, LogError> {
        let (_, schema_id, encoding) = &self.channels[&channel];
        let schema = self
            .schemas
            .get(schema_id)
            .map_or("(no schema)", String::as_str);
        if schema != JOINT_STATE || encoding != "cdr" {
            return Err(self.error(format!(
                "topic `{}` carries `{}` in `{encoding}`: expected {JOINT_STATE} in cdr",
                self.topic,
                super::clip(schema)
            )));
        }
        joint_state::decode(data).map_err(|e| {
            self.error(format!(
                "message {} on `{}`: {e}",
                self.messages + 1,
                self.topic
            ))
        })
    }

    /// The row of one message: the arm's joints picked by name.
    fn row(&mut self, log_time: u64, js: joint_state::JointState) -> Result<Raw<N>, LogError> {
        let k = self.messages;
        let n = js.name.len();
        for (field, len) in [("position", js.position.len()), ("effort", js.effort.len())] {
            if len != n {
                return Err(self.error(format!(
                    "message {k} on `{}`: {n} names but {len} {field} values (effort is needed: torques, or currents with --effort current)",
                    self.topic
                )));
            }
        }
        let has_qd = !js.velocity.is_empty();
        if has_qd && js.velocity.len() != n {
            return Err(self.error(format!(
                "message {k} on `{}`: {n} names but {} velocity values",
                self.topic,
                js.velocity.len()
            )));
        }
        if *self.has_qd.get_or_insert(has_qd) != has_qd {
            return Err(self.error(format!(
                "message {k} on `{}`: velocities {} here but not in the first message",
                self.topic,
                if has_qd { "appear" } else { "are missing" }
            )));
        }
        let order = match &self.order {
            Some((names, order)) if *names == js.name => *order,
            _ => {
                let mut order = [0usize; N];
                for (j, joint) in self.joints.iter().enumerate() {
                    order[j] = js.name.iter().position(|m| m == joint).ok_or_else(|| {
                        self.error(format!(
                            "message {k} on `{}` has no joint `{}` (it has: {})",
                            self.topic,
                            super::clip(joint),
                            super::clip(&js.name.join(", "))
                        ))
                    })?;
                    if js.name.iter().filter(|m| *m == joint).count() > 1 {
                        return Err(self.error(format!(
                            "message {k} on `{}` names joint `{}` twice: which of its values is the arm's is ambiguous",
                            self.topic,
                            super::clip(joint)
                        )));
                    }
                }
                self.order = Some((js.name.clone(), order));
                order
            }
        };
        let pick = |v: &[f64]| SVector::<f64, N>::from_fn(|j, _| v[order[j]]);
        let t = match self.time {
            BagTime::Header => js.stamp(),
            BagTime::Log => {
                joint_state::seconds((log_time / 1_000_000_000) as i64, log_time % 1_000_000_000)
            }
        };
        Ok(Raw {
            t,
            q: self.correction.q(&pick(&js.position)),
            qd: has_qd.then(|| self.correction.qd(&pick(&js.velocity))),
            tau: self.correction.tau(&pick(&js.effort)),
            offset: k,
            segment_start: false,
            early: false,
        })
    }

    /// The end of the bag: an error if the topic never appeared.
    fn end(&self) -> Result<Option<Raw<N>>, LogError> {
        if self.messages > 0 {
            return Ok(None);
        }
        let mut topics: Vec<String> = self
            .channels
            .values()
            .map(|(t, s, _)| {
                let schema = self.schemas.get(s).map_or("?", String::as_str);
                format!("{t} ({schema})")
            })
            .collect();
        topics.sort();
        topics.dedup();
        Err(self.error(format!(
            "no message on topic `{}` (the bag has: {})",
            super::clip(&self.topic),
            if topics.is_empty() {
                "no topics".to_string()
            } else {
                super::clip(&topics.join(", "))
            }
        )))
    }
}
