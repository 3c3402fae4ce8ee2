//! The landing link's report (issue 17): what the ground station's catch and tension law learn
//! of the aircraft over the radio, from the landing order on. The aircraft sends its own
//! estimate of its position and velocity at every 50 Hz sensor sample: the GNSS's horizontal
//! position and velocity and the vertical navigation filter's altitude and climb rate
//! ([`crate::navigation`], designed for the sensors as the landing guidance's is, so that in
//! the reference cycle the two agree sample for sample). The report arrives `latency_s` late
//! (`ground_station.landing.link_latency_s`), and the station extrapolates its position over
//! the latency with its velocity (the reports carry the GNSS time, which both ends share).
//!
//! Between samples the station is taken to dead-reckon the last report exactly: the report's
//! error is held over the sample and added to the aircraft's true state at each physics step
//! (the truth delayed by the latency), which is the dead-reckoned report to within
//! |v error| dt + |a| dt^2 / 2 (3 mm for the prototype's sensors at 50 Hz). A report that is
//! the truth (ideal sensors, no latency) leaves the link's signals bit for bit the truth's.

use std::collections::VecDeque;

use crate::frames::Vec3;
use crate::measurements::OnboardMeasurements;
use crate::navigation::{VerticalEstimate, VerticalFilter, VerticalFilterParams};

/// The report's error against the truth, and the truth delayed by the latency.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct LandingLink {
    filter: Option<VerticalFilter>,
    /// The latency as whole physics steps (s).
    latency_s: f64,
    /// Physics steps of the latency.
    latency_steps: usize,
    /// The last sample's report less the truth: position, velocity (NED, m, m/s).
    error_ned: [Vec3; 2],
    /// The reports as they left the aircraft, one per physics step, the newest last (NED
    /// position, velocity): `latency_steps + 1` of them.
    sent: VecDeque<[Vec3; 2]>,
}

impl LandingLink {
    /// The link from the landing order on, for sensors whose filter is `filter`, with the
    /// latency `latency_s` (s) at the physics step `dt_s` (s); `last_sample`: the sensors'
    /// (measured, true) sample at the order, which starts the aircraft's filter.
    pub(crate) fn new(
        filter: Option<&VerticalFilterParams>,
        latency_s: f64,
        dt_s: f64,
        last_sample: Option<&(OnboardMeasurements, OnboardMeasurements)>,
    ) -> Self {
        let latency_steps = (latency_s / dt_s).round() as usize;
        let mut link = Self {
            filter: filter.map(VerticalFilter::new),
            latency_s: latency_steps as f64 * dt_s,
            latency_steps,
            error_ned: [Vec3::zeros(); 2],
            sent: VecDeque::with_capacity(latency_steps + 1),
        };
        if let Some((measured, truth)) = last_sample {
            link.sample(measured, truth);
        }
        link
    }

    /// One sensor sample: the aircraft's report of `measured` (its filter on it), against
    /// `truth`, the same sample without the sensors' errors.
    pub(crate) fn sample(&mut self, measured: &OnboardMeasurements, truth: &OnboardMeasurements) {
        let report = match &mut self.filter {
            Some(f) => f.filtered(measured),
            None => *measured,
        };
        let d = |a: [f64; 3], b: [f64; 3]| Vec3::new(a[0] - b[0], a[1] - b[1], b[2] - a[2]);
        self.error_ned = [
            d(report.position_xyz_m, truth.position_xyz_m),
            d(report.velocity_xyz_m_s, truth.velocity_xyz_m_s),
        ];
    }

    /// The aircraft's vertical navigation filter's estimate of the last sample (`None`
    /// without a filter).
    pub(crate) fn estimate(&self) -> Option<VerticalEstimate> {
        self.filter.and_then(|f| f.state())
    }

    /// At one physics step, the aircraft truly at `position_ned_m`, `velocity_ned_m_s`: what the
    /// station's report says less the truth now (position, velocity, NED), `None` when it is
    /// the truth.
    pub(crate) fn offset(
        &mut self,
        position_ned_m: &Vec3,
        velocity_ned_m_s: &Vec3,
    ) -> Option<[Vec3; 2]> {
        let [ep, ev] = self.error_ned;
        if self.latency_steps == 0 {
            return (ep != Vec3::zeros() || ev != Vec3::zeros()).then_some([ep, ev]);
        }
        if self.sent.len() > self.latency_steps {
            self.sent.pop_front();
        }
        self.sent
            .push_back([position_ned_m + ep, velocity_ned_m_s + ev]);
        // Before the latency has passed since the order, the oldest report there is.
        let [p, v] = self.sent[0];
        let p_now = p + v * self.latency_s;
        Some([p_now - position_ned_m, v - velocity_ned_m_s])
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const DT_S: f64 = 0.001;

    fn at(position_xyz_m: [f64; 3], velocity_xyz_m_s: [f64; 3]) -> OnboardMeasurements {
        OnboardMeasurements {
            position_xyz_m,
            velocity_xyz_m_s,
            ..Default::default()
        }
    }

    #[test]
    fn a_true_report_without_latency_is_the_truth() {
        let truth = at([3.0, 1.0, 2.0], [-9.0, 0.5, -0.6]);
        let mut link = LandingLink::new(None, 0.0, DT_S, Some(&(truth, truth)));
        let (p, v) = (Vec3::new(3.0, 1.0, -2.0), Vec3::new(-9.0, 0.5, 0.6));
        assert_eq!(link.offset(&p, &v), None);
    }

    #[test]
    fn the_report_carries_the_sensors_error_in_ned() {
        let truth = at([3.0, 1.0, 2.0], [-9.0, 0.5, -0.6]);
        let measured = at([3.4, 1.0, 2.25], [-9.0, 0.6, -0.6]);
        let mut link = LandingLink::new(None, 0.0, DT_S, Some(&(measured, truth)));
        let [dp, dv] = link
            .offset(&Vec3::new(3.0, 1.0, -2.0), &Vec3::zeros())
            .unwrap();
        // Up 0.25 m is -0.25 m down.
        assert!((dp - Vec3::new(0.4, 0.0, -0.25)).norm() < 1e-12, "{dp}");
        assert!((dv - Vec3::new(0.0, 0.1, 0.0)).norm() < 1e-12, "{dv}");
    }

    #[test]
    fn the_latency_delays_the_report_and_the_station_extrapolates_its_position() {
        // Accelerating at a along north: the report of t - L extrapolated by its velocity
        // is a L^2 / 2 short of the truth, its velocity a L.
        let (latency, a) = (0.1, 2.0);
        let truth = at([0.0; 3], [0.0; 3]);
        let mut link = LandingLink::new(None, latency, DT_S, Some(&(truth, truth)));
        let mut last = None;
        for k in 0..1000 {
            let t = f64::from(k) * DT_S;
            let p = Vec3::new(0.5 * a * t * t, 0.0, -10.0);
            let v = Vec3::new(a * t, 0.0, 0.0);
            last = link.offset(&p, &v);
        }
        let [dp, dv] = last.unwrap();
        assert!((dp.x + 0.5 * a * latency * latency).abs() < 1e-9, "{dp}");
        assert!((dv.x + a * latency).abs() < 1e-9, "{dv}");
        assert!(dp.y.abs() + dp.z.abs() + dv.y.abs() + dv.z.abs() < 1e-12);
        // At a constant velocity the extrapolation is exact.
        let mut link = LandingLink::new(None, latency, DT_S, Some(&(truth, truth)));
        for k in 0..1000 {
            let t = f64::from(k) * DT_S;
            let v = Vec3::new(-9.0, 1.0, 0.5);
            last = link.offset(&(v * t), &v);
        }
        let [dp, dv] = last.unwrap();
        assert!(dp.norm() < 1e-9 && dv.norm() < 1e-12, "{dp} {dv}");
    }

    #[test]
    fn the_filter_shapes_the_reported_altitude() {
        // A GNSS altitude 0.5 m high in one sample moves the filtered report by the filter's
        // first correction dt k1 = 3 dt / tau only.
        let f = VerticalFilterParams {
            time_constant_s: 4.0,
        };
        let level = |z: f64| OnboardMeasurements {
            position_xyz_m: [0.0, 0.0, z],
            specific_force_body_m_s2: [0.0, 0.0, -crate::frames::G_M_S2],
            ..Default::default()
        };
        let mut link = LandingLink::new(Some(&f), 0.0, DT_S, Some(&(level(5.0), level(5.0))));
        link.sample(&level(5.5), &level(5.0));
        let [dp, _] = link
            .offset(&Vec3::new(0.0, 0.0, -5.0), &Vec3::zeros())
            .unwrap();
        let expected = 3.0 * crate::navigation::SAMPLE_PERIOD_S / 4.0 * 0.5;
        assert!((dp.z + expected).abs() < 1e-12, "{dp}");
    }
}
