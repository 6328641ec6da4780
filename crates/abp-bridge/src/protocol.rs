//! The JSON-lines protocol (version [`PROTOCOL_VERSION`]; `docs/bridge.md`): one
//! request object per line in, one reply object per line out, in order.

use std::collections::BTreeMap;

use abp_core::{ContactRef, LocationAxis};
use abp_loop::ThresholdDecision;
use serde::Deserialize;
use serde::de::DeserializeOwned;
use serde_json::value::RawValue;

use crate::spec::{AnySession, AnyStep, PolicyKind, SessionSpec};
use crate::{BridgeError, Result, Served};

mod message;
mod tap;
use message::Message;
use tap::TapShape;

/// The protocol name `hello` replies with.
pub const PROTOCOL_NAME: &str = "abp-bridge";
/// The protocol version this server speaks.
pub const PROTOCOL_VERSION: u64 = 1;
/// Most sessions one connection may hold at once.
pub const MAX_SESSIONS: usize = 256;

/// serde_json's message without its `at line 1 column N` suffix (one line per message).
fn strip_position(e: &serde_json::Error) -> String {
    let text = e.to_string();
    match text.rfind(" at line ") {
        Some(i) => text[..i].to_string(),
        None => text,
    }
}

/// A number or a list of numbers.
#[derive(Deserialize)]
#[serde(untagged)]
enum OneOrMany<T> {
    One(T),
    Many(Vec<T>),
}

impl<T> OneOrMany<T> {
    fn into_vec(self) -> Vec<T> {
        match self {
            OneOrMany::One(v) => vec![v],
            OneOrMany::Many(v) => v,
        }
    }
}

fn get_list<T: DeserializeOwned>(msg: &Message<'_>, name: &str) -> Result<Option<Vec<T>>> {
    Ok(msg.get::<OneOrMany<T>>(name)?.map(OneOrMany::into_vec))
}

/// The options of a `configure` message.
fn session_spec(msg: &Message<'_>) -> Result<SessionSpec> {
    let policy = PolicyKind::parse(&msg.req::<String>("policy")?)?;
    let theta_id = get_list::<f64>(msg, "theta_id")?
        .ok_or_else(|| BridgeError::field("theta_id", "missing"))?;
    let mut spec = SessionSpec::new(policy, theta_id);
    if let Some(v) = msg.get("theta_loc")? {
        spec.theta_loc = v;
    }
    spec.fixation = get_list(msg, "fixation")?;
    spec.sigma = get_list(msg, "sigma")?;
    if let Some(v) = msg.get("initial")? {
        spec.initial = v;
    }
    spec.stride = get_list(msg, "stride")?;
    if let Some(v) = msg.get("max_hypotheses")? {
        spec.info.max_hypotheses = v;
    }
    if let Some(v) = msg.get("mass_fraction")? {
        spec.info.mass_fraction = v;
    }
    if let Some(v) = msg.get("max_contacts")? {
        spec.max_contacts = v;
    }
    if let Some(v) = msg.get("min_contacts")? {
        spec.min_contacts = v;
    }
    if let Some(v) = msg.get("seed")? {
        spec.seed = v;
    }
    Ok(spec)
}

/// What the connection should do after a reply.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Control {
    /// Read the next message.
    Continue,
    /// The client said `bye`: close the connection.
    Close,
}

/// The state of one client connection: whether it said `hello`, and its sessions.
#[derive(Debug)]
pub struct Connection<'s> {
    served: &'s Served,
    greeted: bool,
    sessions: BTreeMap<String, AnySession>,
    tap: Vec<f64>,
    tap_shape: TapShape,
    row: Vec<f64>,
}

impl<'s> Connection<'s> {
    /// A new connection to `served`.
    pub fn new(served: &'s Served) -> Self {
        Self {
            served,
            greeted: false,
            sessions: BTreeMap::new(),
            tap: Vec::new(),
            tap_shape: TapShape::default(),
            row: Vec::new(),
        }
    }

    /// Handles one request line (without its newline) and appends exactly one reply
    /// line (with its newline) to `out`. A bad message gets an `error` reply; the
    /// connection and its sessions carry on.
    pub fn handle(&mut self, line: &[u8], out: &mut Vec<u8>) -> Control {
        let msg = match Message::parse(line, &mut self.tap, &mut self.tap_shape) {
            Ok(m) => m,
            Err(e) => {
                write_error(out, None, None, &e);
                return Control::Continue;
            }
        };
        let id = msg.raw("id");
        let start = out.len();
        let control = match self.dispatch(&msg, id, out) {
            Ok(control) => control,
            Err(e) => {
                out.truncate(start);
                let session = msg.get::<String>("session").ok().flatten();
                write_error(out, id, session.as_deref(), &e);
                Control::Continue
            }
        };
        msg.recycle(&mut self.tap_shape);
        control
    }

    fn dispatch(
        &mut self,
        msg: &Message<'_>,
        id: Option<&RawValue>,
        out: &mut Vec<u8>,
    ) -> Result<Control> {
        let op: String = msg.req("op")?;
        if !self.greeted && op != "hello" {
            return Err(BridgeError::field(
                "op",
                format!(
                    "`{op}` before `hello`: start with {{\"op\":\"hello\",\"version\":{PROTOCOL_VERSION}}}"
                ),
            ));
        }
        match op.as_str() {
            "hello" => {
                msg.only("hello", &["version"])?;
                let version: u64 = msg.req("version")?;
                if version != PROTOCOL_VERSION {
                    return Err(BridgeError::field(
                        "version",
                        format!("this server speaks version {PROTOCOL_VERSION}, not {version}"),
                    ));
                }
                self.greeted = true;
                self.write_hello(id, out);
            }
            "configure" => {
                msg.only(
                    "configure",
                    &[
                        "session",
                        "policy",
                        "theta_id",
                        "theta_loc",
                        "fixation",
                        "sigma",
                        "initial",
                        "stride",
                        "max_hypotheses",
                        "mass_fraction",
                        "max_contacts",
                        "min_contacts",
                        "seed",
                    ],
                )?;
                let name: String = msg.req("session")?;
                if !self.sessions.contains_key(&name) && self.sessions.len() >= MAX_SESSIONS {
                    return Err(BridgeError::field(
                        "session",
                        format!(
                            "this connection already holds {MAX_SESSIONS} sessions; close one first"
                        ),
                    ));
                }
                let spec = session_spec(msg)?;
                let session = AnySession::new(&spec, self.served)?;
                begin(out, "configured", id, &name);
                field(out, "kind", &session.kind());
                field(out, "policy", &spec.policy.name());
                field(out, "next_action", &session.next_action());
                end(out);
                self.sessions.insert(name, session);
            }
            "contact" => {
                msg.only("contact", &["session", "tap", "log_likelihood", "moved"])?;
                let name: String = msg.req("session")?;
                let session = session_mut(&mut self.sessions, &name)?;
                let has_tap = msg.raw("tap").is_some();
                let has_row = msg.raw("log_likelihood").is_some();
                if has_tap == has_row {
                    return Err(BridgeError::field(
                        "tap",
                        "give exactly one of `tap` (samples x channels) and `log_likelihood`",
                    ));
                }
                if let Some(moved) = msg.get::<Vec<i64>>("moved")? {
                    session.moved(&moved).map_err(|e| rename(e, "moved"))?;
                }
                let step = if has_tap {
                    let (samples, channels) = session.contact_shape();
                    msg.tap(samples, channels, &mut self.tap)?;
                    let contact = ContactRef::new(samples, channels, &self.tap)
                        .map_err(|e| BridgeError::field("tap", e.to_string()))?;
                    session.observe(contact)?
                } else {
                    self.row.clear();
                    let row: Vec<f64> = msg.req("log_likelihood")?;
                    if row.len() != session.row_len() {
                        return Err(BridgeError::field(
                            "log_likelihood",
                            format!("has {} entries, expected {}", row.len(), session.row_len()),
                        ));
                    }
                    self.row = row;
                    session
                        .observe_log_likelihood(&self.row)
                        .map_err(|e| rename_filter(e, "log_likelihood"))?
                };
                write_step(out, id, &name, &step);
            }
            "moved" => {
                msg.only("moved", &["session", "move"])?;
                let name: String = msg.req("session")?;
                let session = session_mut(&mut self.sessions, &name)?;
                let deltas: Vec<i64> = msg.req("move")?;
                session.moved(&deltas)?;
                begin(out, "moved", id, &name);
                end(out);
            }
            "reset" => {
                msg.only("reset", &["session"])?;
                let name: String = msg.req("session")?;
                let session = session_mut(&mut self.sessions, &name)?;
                session.reset()?;
                begin(out, "reset", id, &name);
                field(out, "next_action", &session.next_action());
                end(out);
            }
            "close" => {
                msg.only("close", &["session"])?;
                let name: String = msg.req("session")?;
                if self.sessions.remove(&name).is_none() {
                    return Err(no_session(&name));
                }
                begin(out, "closed", id, &name);
                end(out);
            }
            "bye" => {
                msg.only("bye", &[])?;
                out.extend_from_slice(b"{\"op\":\"bye\"");
                write_id(out, id);
                end(out);
                return Ok(Control::Close);
            }
            other => {
                return Err(BridgeError::field(
                    "op",
                    format!(
                        "unknown op {other:?}; one of hello, configure, contact, moved, reset, close, bye"
                    ),
                ));
            }
        }
        Ok(Control::Continue)
    }

    fn write_hello(&self, id: Option<&RawValue>, out: &mut Vec<u8>) {
        out.extend_from_slice(b"{\"op\":\"hello\"");
        write_id(out, id);
        field(out, "protocol", &PROTOCOL_NAME);
        field(out, "version", &PROTOCOL_VERSION);
        field(
            out,
            "server",
            &concat!("abp-bridge ", env!("CARGO_PKG_VERSION")),
        );
        field(out, "source", &self.served.source);
        let names: Vec<&str> = PolicyKind::ALL.iter().map(|(n, _)| *n).collect();
        field(out, "policies", &names);
        out.extend_from_slice(b",\"tapper\":");
        match &self.served.tapper {
            Some(m) => {
                let space = m.space();
                out.push(b'{');
                raw_field(out, "n_classes", &m.n_classes());
                field(out, "n_loc", &space.n_loc());
                field(out, "n_id", &space.n_id());
                field(out, "samples", &m.samples());
                field(out, "channels", &m.channels());
                out.extend_from_slice(b",\"location\":[");
                for (k, a) in space.location().axes().iter().enumerate() {
                    if k > 0 {
                        out.push(b',');
                    }
                    write_axis(out, a);
                }
                out.push(b']');
                field(out, "identity", &space.identity().labels);
                out.push(b'}');
            }
            None => out.extend_from_slice(b"null"),
        }
        out.extend_from_slice(b",\"action\":");
        match &self.served.action {
            Some(m) => {
                let (samples, channels) = m.contact_shape();
                out.push(b'{');
                raw_field(out, "n_actions", &m.n_actions());
                field(out, "n_objects", &m.n_objects());
                field(out, "samples", &samples);
                field(out, "channels", &channels);
                out.extend_from_slice(b",\"axis\":");
                write_axis(out, m.action_axis());
                field(out, "identity", &m.identity().labels);
                out.push(b'}');
            }
            None => out.extend_from_slice(b"null"),
        }
        end(out);
    }
}

fn session_mut<'a>(
    sessions: &'a mut BTreeMap<String, AnySession>,
    name: &str,
) -> Result<&'a mut AnySession> {
    sessions.get_mut(name).ok_or_else(|| no_session(name))
}

fn no_session(name: &str) -> BridgeError {
    BridgeError::field(
        "session",
        format!("no session {name:?} on this connection: `configure` it first"),
    )
}

/// A move error reported under the field the client used.
fn rename(e: BridgeError, to: &str) -> BridgeError {
    match e {
        BridgeError::Field { field, reason } if field == "move" => BridgeError::field(to, reason),
        other => other,
    }
}

/// A filter error about a row the caller gave, reported under that field.
fn rename_filter(e: BridgeError, to: &str) -> BridgeError {
    match e {
        BridgeError::Loop(abp_loop::LoopError::Filter(f)) => BridgeError::field(to, f.to_string()),
        other => other,
    }
}

fn write_id(out: &mut Vec<u8>, id: Option<&RawValue>) {
    if let Some(id) = id {
        out.extend_from_slice(b",\"id\":");
        out.extend_from_slice(id.get().as_bytes());
    }
}

fn begin(out: &mut Vec<u8>, op: &str, id: Option<&RawValue>, session: &str) {
    out.extend_from_slice(b"{\"op\":");
    value(out, &op);
    write_id(out, id);
    field(out, "session", &session);
}

fn end(out: &mut Vec<u8>) {
    out.extend_from_slice(b"}\n");
}

fn value<T: serde::Serialize + ?Sized>(out: &mut Vec<u8>, v: &T) {
    // Serialising plain data into a Vec cannot fail; a non-finite float becomes null.
    if serde_json::to_writer(&mut *out, v).is_err() {
        out.extend_from_slice(b"null");
    }
}

/// `"name":value` with a leading comma.
fn field<T: serde::Serialize + ?Sized>(out: &mut Vec<u8>, name: &str, v: &T) {
    out.push(b',');
    raw_field(out, name, v);
}

/// `"name":value` without a leading comma.
fn raw_field<T: serde::Serialize + ?Sized>(out: &mut Vec<u8>, name: &str, v: &T) {
    value(out, name);
    out.push(b':');
    value(out, v);
}

fn write_axis(out: &mut Vec<u8>, a: &LocationAxis) {
    out.push(b'{');
    raw_field(out, "name", &a.name);
    field(out, "unit", &a.unit);
    field(out, "origin", &a.origin);
    field(out, "step", &a.step);
    field(out, "classes", &a.classes);
    out.push(b'}');
}

fn write_decisions(out: &mut Vec<u8>, decisions: &[ThresholdDecision]) {
    out.extend_from_slice(b",\"decisions\":[");
    for (k, d) in decisions.iter().enumerate() {
        if k > 0 {
            out.push(b',');
        }
        out.push(b'{');
        raw_field(out, "threshold", &d.threshold);
        field(out, "contacts", &d.contacts);
        field(out, "identity", &d.identity);
        if let Some(l) = d.location {
            field(out, "location", &l);
        }
        field(out, "capped", &d.capped);
        out.push(b'}');
    }
    out.push(b']');
}

fn write_step(out: &mut Vec<u8>, id: Option<&RawValue>, session: &str, step: &AnyStep) {
    begin(out, "step", id, session);
    match step {
        AnyStep::Tapper(s) => {
            field(out, "contacts", &s.contacts);
            field(out, "map_identity", &s.map_identity);
            field(out, "map_location", &s.map_location);
            field(out, "max_identity", &s.max_identity);
            field(out, "identity_marginal", &s.identity_marginal);
            field(out, "location_marginal", &s.location_marginal);
            write_decisions(out, &s.decisions);
            field(out, "done", &s.done);
            field(out, "next_move", &s.next_move.as_ref().map(|m| m.deltas()));
        }
        AnyStep::Action(s) => {
            field(out, "contacts", &s.contacts);
            field(out, "action", &s.action);
            field(out, "map_identity", &s.map_identity);
            field(out, "max_identity", &s.max_identity);
            field(out, "identity_marginal", &s.identity_marginal);
            write_decisions(out, &s.decisions);
            field(out, "done", &s.done);
            field(out, "next_action", &s.next_action);
        }
    }
    end(out);
}

/// Appends an `error` reply naming the field at fault (when the error is about one).
fn write_error(out: &mut Vec<u8>, id: Option<&RawValue>, session: Option<&str>, e: &BridgeError) {
    out.extend_from_slice(b"{\"op\":\"error\"");
    write_id(out, id);
    if let Some(s) = session {
        field(out, "session", &s);
    }
    field(out, "field", &e.field_name());
    field(out, "message", &e.to_string());
    end(out);
}

/// Appends an `error` reply for a line the server could not read at all.
pub fn write_line_error(out: &mut Vec<u8>, reason: &str) {
    write_error(
        out,
        None,
        None,
        &BridgeError::NotJson {
            reason: reason.to_string(),
        },
    );
}
