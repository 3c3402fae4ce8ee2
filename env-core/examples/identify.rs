//! The paper's identification (Sec. III-A, eq. 9) on the default 6-DOF plant: prints the
//! identified roll and pitch models next to Table II's.
//!
//! `cargo run --release -p tetherfly-core --example identify`

use tetherfly_core::identification::{Channel, IdentificationParams, identify};
use tetherfly_core::sim::SimParams;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let sim = SimParams::default();
    let p = IdentificationParams::default();
    println!(
        "{:<6} {:>9} {:>9} {:>9} | {:>9} {:>9} {:>9}",
        "", "a (1/s)", "b (1/s2)", "-b/a", "Table a", "Table b", "Table -b/a"
    );
    for (channel, a, b) in [(Channel::Roll, -2.3, 12.6), (Channel::Pitch, -4.65, 30.0)] {
        let m = identify(&sim, channel, &p, 0)?;
        println!(
            "{:<6} {:9.2} {:9.2} {:9.2} | {:9.2} {:9.2} {:9.2}   (cost {:.3})",
            format!("{channel:?}"),
            m.a_1_s,
            m.b_1_s2,
            m.gain_1_s,
            a,
            b,
            -b / a,
            m.cost
        );
    }
    Ok(())
}
