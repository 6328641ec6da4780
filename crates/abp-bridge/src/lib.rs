//! The JSON-lines robot bridge of abp: a robot (in any language) configures online
//! perception sessions, sends contacts and gets back the belief summary, the
//! decisions and the next move or action, over stdin/stdout or loopback TCP.
//!
//! The protocol is in `docs/bridge.md`; `cargo xtask serve` runs the server.
//! [`spec`] is also the session factory of the Python package.

mod error;
pub mod protocol;
mod served;
pub mod server;
pub mod spec;

pub use error::{BridgeError, Result};
pub use protocol::{Connection, Control, PROTOCOL_VERSION};
pub use served::Served;
pub use server::{Ended, bind, serve_lines, serve_stdio, serve_tcp};
pub use spec::{AnySession, AnyStep, PolicyKind, SessionSpec};
