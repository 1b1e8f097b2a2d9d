//! The options of an SLCAN gateway (`--serve-slcan`, `--slcan-expose`, `--slcan-allow`)
//! shared by `hw sim` and `hw devices`, and serving one with its address and, when it
//! listens outside loopback, the exposure announced on stderr.
//!
//! May touch: axel-hw's SLCAN gateway.

use std::io::Write;
use std::net::IpAddr;

use axel_hw::bus::slcan_gateway::{GatewayAccess, SlcanGateway};
use axel_hw::bus::virtual_bus::VirtualBus;
use clap::Args;

/// Who may reach an SLCAN gateway.
#[derive(Debug, Args, serde::Serialize)]
pub struct GatewayArgs {
    /// Listen on an address outside loopback (e.g. 0.0.0.0:7011): whoever reaches the port
    /// can put frames on the bus and drive the motors. Without it such an address is
    /// refused; a warning naming the exposure is printed when it is given.
    #[arg(long, requires = "serve_slcan")]
    pub slcan_expose: bool,
    /// Serve only clients from this address (repeatable); every other client is
    /// disconnected as it connects. Default: loopback clients only, or any client with
    /// --slcan-expose.
    #[arg(long, value_name = "ADDR", requires = "serve_slcan")]
    pub slcan_allow: Vec<IpAddr>,
}

impl GatewayArgs {
    /// The access policy these options ask for.
    fn access(&self) -> GatewayAccess {
        GatewayAccess {
            expose: self.slcan_expose,
            allow: self.slcan_allow.clone(),
        }
    }
}

/// Serves `bus` as an SLCAN adapter at `bind` under `args`' policy; prints the address it
/// listens on, and the exposure when that is not loopback, on stderr.
pub fn serve(bus: &VirtualBus, bind: &str, args: &GatewayArgs) -> anyhow::Result<SlcanGateway> {
    let gateway = SlcanGateway::serve_with(bus, bind, &args.access())?;
    if let Some(warning) = gateway.exposure() {
        eprintln!("warning: {warning}");
    }
    eprintln!("serving SLCAN on {}", gateway.addr());
    let _ = std::io::stderr().flush();
    Ok(gateway)
}

/// Reports on stderr how many clients the gateway turned away (none: nothing printed).
pub fn report_refused(gateway: &SlcanGateway) {
    let n = gateway.refused();
    if n > 0 {
        eprintln!("the SLCAN gateway refused {n} client(s) not allowed to connect");
    }
}
