//! Prints the trim of the default glider in level flight and its unpowered glide.
//!
//! `cargo run --release -p tetherfly-core --example trim`

use tetherfly_core::aircraft::AircraftParams;
use tetherfly_core::trim::{trim_glide, trim_straight_flight};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let p = AircraftParams::default();
    println!(
        "| airspeed | alpha | elevator | thrust delivered | thrust command | thrust available |\n|---|---|---|---|---|---|"
    );
    for v in [9.0, 13.0, 16.0] {
        let t = trim_straight_flight(&p, v, 0.0).ok_or("no trim")?;
        println!(
            "| {v} m/s | {:.2} deg | {:+.1} deg | {:.2} N | {} | {:.2} N |",
            t.alpha_rad.to_degrees(),
            t.elevator_rad.to_degrees(),
            t.thrust_n,
            t.thrust_command_n
                .map_or("beyond the motor".into(), |c| format!("{c:.2} N")),
            p.propulsion.available_thrust_n(v)
        );
    }
    let g = trim_glide(&p, 13.0).ok_or("no glide")?;
    println!(
        "glide at 13 m/s: flight path {:.2} deg, glide ratio {:.2}",
        g.flight_path_rad.to_degrees(),
        1.0 / (-g.flight_path_rad).tan()
    );
    Ok(())
}
