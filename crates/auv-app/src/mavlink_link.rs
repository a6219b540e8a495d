//! A live MAVLink 2 link (the `mavlink` crate's transports, `ardupilotmega` dialect), with
//! addresses written as MAVProxy and pymavlink write them, a reader thread, and reconnection.
//!
//! Addresses ([`parse_address`]):
//!
//! | written            | means                                                   |
//! |--------------------|---------------------------------------------------------|
//! | `tcp:HOST:PORT`    | connect to a TCP server (BlueOS, SITL, MAVProxy output) |
//! | `tcpin:HOST:PORT`  | listen for one TCP client                               |
//! | `udpin:HOST:PORT`  | listen for UDP packets (and answer their sender)        |
//! | `udp:HOST:PORT`    | the same (pymavlink's default for `udp:`)               |
//! | `udpout:HOST:PORT` | send UDP packets to HOST:PORT                           |
//! | `udpbcast:HOST:PORT` | broadcast UDP                                         |
//! | `DEVICE:BAUD`, `DEVICE,BAUD`, `serial:DEVICE:BAUD` | a serial port (`/dev/ttyACM0:115200`, `COM3:57600`); `DEVICE` alone at 115200 baud |
//!
//! The reader thread hands every message to a channel; when a TCP client's server goes away
//! (a vehicle that reboots, a router restarted) it connects again every second, so a link that
//! comes back is used again without the user doing anything.

use auv_io::InputError;
use mavlink::dialects::ardupilotmega::MavMessage;
use mavlink::error::MessageReadError;
use mavlink::{MavConnection, MavHeader};
use std::sync::mpsc::{Receiver, Sender};
use std::sync::{Arc, Mutex};
use std::time::Duration;

/// A connection of the `ardupilotmega` dialect.
type Conn = mavlink::Connection<MavMessage>;

/// What the reader thread hands over.
#[derive(Debug)]
pub enum Incoming {
    /// A message that checked (its CRC) from `header`'s system and component.
    Message(MavHeader, Box<MavMessage>),
    /// The link went down (the reason); the thread tries again.
    Down(String),
    /// The link is up again.
    Up,
}

/// The `mavlink` crate's form of a pymavlink/MAVProxy address; `flag` names it in errors.
pub fn parse_address(flag: &str, address: &str) -> Result<String, InputError> {
    let bad = |why: &str| {
        InputError::file(
            flag,
            format!("`{address}`: {why}; write tcp:HOST:PORT, tcpin:HOST:PORT, udpin:HOST:PORT, udpout:HOST:PORT or a serial DEVICE:BAUD"),
        )
    };
    let host_port = |rest: &str| -> Result<(), InputError> {
        let (host, port) = rest.rsplit_once(':').ok_or_else(|| bad("no :PORT"))?;
        if host.is_empty() {
            return Err(bad("no HOST"));
        }
        port.parse::<u16>()
            .map_err(|_| bad("the port is not a number from 0 to 65535"))?;
        Ok(())
    };
    if let Some((scheme, rest)) = address.split_once(':') {
        let mapped = match scheme {
            "tcp" | "tcpout" => Some("tcpout"),
            "tcpin" => Some("tcpin"),
            "udp" | "udpin" => Some("udpin"),
            "udpout" => Some("udpout"),
            "udpbcast" => Some("udpbcast"),
            _ => None,
        };
        if let Some(m) = mapped {
            host_port(rest)?;
            return Ok(format!("{m}:{rest}"));
        }
    }
    // A serial device.
    let dev = address.strip_prefix("serial:").unwrap_or(address);
    let (device, baud) = match dev.rsplit_once([':', ',']) {
        Some((d, b)) if !b.is_empty() && b.bytes().all(|c| c.is_ascii_digit()) => (d, b),
        _ => (dev, "115200"),
    };
    let baud_rate: u32 = baud
        .parse()
        .map_err(|_| bad("the baud rate is too large"))?;
    let looks_serial = device.starts_with('/') || device.to_ascii_uppercase().starts_with("COM");
    if device.is_empty() || !looks_serial || baud_rate == 0 {
        return Err(bad("not an address or serial device"));
    }
    Ok(format!("serial:{device}:{baud_rate}"))
}

/// A live link: the messages come through [`Link::incoming`]; [`Link::send`] sends.
pub struct Link {
    conn: Arc<Mutex<Option<Arc<Conn>>>>,
    incoming: Receiver<Incoming>,
    header: MavHeader,
}

fn open(address: &str) -> std::io::Result<Conn> {
    let mut c = mavlink::connect::<MavMessage>(address)?;
    c.set_protocol_version(mavlink::MavlinkVersion::V2);
    c.set_allow_recv_any_version(true);
    Ok(c)
}

/// Whether a read error is the link going down (rather than a timeout or a bad packet).
fn is_down(e: &MessageReadError) -> bool {
    use std::io::ErrorKind::*;
    match e {
        MessageReadError::Io(e) => !matches!(e.kind(), WouldBlock | TimedOut | Interrupted),
        MessageReadError::Parse(_) => false,
    }
}

impl Link {
    /// Connects to `address` (already in the crate's form, see [`parse_address`]) and starts
    /// the reader; messages are sent as `system_id`/`component_id`. The first connection's
    /// failure is returned; later ones are retried.
    pub fn connect(address: &str, system_id: u8, component_id: u8) -> std::io::Result<Self> {
        let first = Arc::new(open(address)?);
        let conn = Arc::new(Mutex::new(Some(first)));
        let (tx, incoming) = std::sync::mpsc::channel();
        let shared = Arc::clone(&conn);
        let addr = address.to_string();
        std::thread::spawn(move || read_loop(&addr, &shared, &tx));
        Ok(Self {
            conn,
            incoming,
            header: MavHeader {
                system_id: system_id.into(),
                component_id,
                sequence: 0,
            },
        })
    }

    /// The channel of what comes in.
    pub fn incoming(&self) -> &Receiver<Incoming> {
        &self.incoming
    }

    /// Sends `message`; false when the link is down or the write failed.
    pub fn send(&self, message: &MavMessage) -> bool {
        let c = self.conn.lock().ok().and_then(|g| g.clone());
        c.is_some_and(|c| c.send(&self.header, message).is_ok())
    }
}

/// The reader thread: every message to `tx`; on a link going down, connect again each second
/// (TCP clients and serial ports; a listening socket keeps listening).
fn read_loop(address: &str, conn: &Mutex<Option<Arc<Conn>>>, tx: &Sender<Incoming>) {
    loop {
        let c = conn.lock().ok().and_then(|g| g.clone());
        let Some(c) = c else {
            std::thread::sleep(Duration::from_secs(1));
            match open(address) {
                Ok(n) => {
                    if let Ok(mut g) = conn.lock() {
                        *g = Some(Arc::new(n));
                    }
                    if tx.send(Incoming::Up).is_err() {
                        return;
                    }
                }
                Err(_) => continue,
            }
            continue;
        };
        match c.recv() {
            Ok((h, m)) => {
                if tx.send(Incoming::Message(h, Box::new(m))).is_err() {
                    return;
                }
            }
            Err(e) if is_down(&e) => {
                if let Ok(mut g) = conn.lock() {
                    *g = None;
                }
                if tx.send(Incoming::Down(e.to_string())).is_err() {
                    return;
                }
            }
            Err(_) => {}
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn pymavlink_addresses_map_to_the_crates() {
        let p = |a| parse_address("--connect", a);
        assert_eq!(p("tcp:127.0.0.1:5760").unwrap(), "tcpout:127.0.0.1:5760");
        assert_eq!(p("tcpin:0.0.0.0:5760").unwrap(), "tcpin:0.0.0.0:5760");
        assert_eq!(p("udpin:0.0.0.0:14550").unwrap(), "udpin:0.0.0.0:14550");
        assert_eq!(p("udp:0.0.0.0:14550").unwrap(), "udpin:0.0.0.0:14550");
        assert_eq!(
            p("udpout:192.168.2.2:14550").unwrap(),
            "udpout:192.168.2.2:14550"
        );
        assert_eq!(
            p("/dev/ttyACM0:57600").unwrap(),
            "serial:/dev/ttyACM0:57600"
        );
        assert_eq!(
            p("/dev/ttyACM0,57600").unwrap(),
            "serial:/dev/ttyACM0:57600"
        );
        assert_eq!(p("/dev/ttyUSB1").unwrap(), "serial:/dev/ttyUSB1:115200");
        assert_eq!(p("COM3:57600").unwrap(), "serial:COM3:57600");
        for bad in [
            "tcp:5760",
            "tcp:host:port",
            "udpin::14550",
            "nonsense",
            "tcp:h:70000",
        ] {
            let e = p(bad).unwrap_err();
            assert_eq!(e.source_name, "--connect", "{bad}");
            assert!(e.reason.contains(bad), "{e}");
        }
    }
}
