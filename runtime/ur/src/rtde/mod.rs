//! Universal Robots RTDE: the sans-IO codec, a blocking client, and a virtual robot server.
//!
//! `codec` turns bytes into typed packages and back (no I/O); `client` drives it over a
//! `std::net::TcpStream`; `server` is the virtual robot used by tests and `faac virtual-robot`,
//! with its motion behind the `plant::VirtualPlant` trait; `modes` holds the mode and state
//! codes both sides share; `netft_server` is a virtual ATI Net F/T (RDT over UDP) for tests.

pub mod client;
pub mod codec;
#[doc(hidden)]
pub mod fuzz;
pub mod modes;
pub mod netft_server;
pub mod plant;
pub mod server;
