//! What each tether pull does, a pull being a spring-measured impulse (k x_s / 2 above
//! [`super::IMPULSE_THRESHOLD_N`], the paper's own reading of the force): whether the spring
//! reached its end stop, the largest true line tension and the airspeed dip over the pull and
//! the [`PULL_AFTERMATH_S`] after it (the aircraft decelerates once the pull is over too).

use super::PULL_AFTERMATH_S;
use crate::telemetry::Record;

/// One pull, from its first sample above the threshold to [`PULL_AFTERMATH_S`] after its end.
#[derive(Debug, Clone, Copy)]
struct Pull {
    airspeed_start_m_s: f64,
    airspeed_min_m_s: f64,
    tension_max_n: f64,
    reached_end_stop: bool,
    /// Time the spring fell below the threshold, once it has (s).
    ended_s: Option<f64>,
}

impl Pull {
    fn take(&mut self, r: &Record, end_stop_m: f64) {
        self.airspeed_min_m_s = self.airspeed_min_m_s.min(r.airspeed_m_s);
        self.tension_max_n = self.tension_max_n.max(r.tether_tension_n);
        if self.ended_s.is_none() {
            self.reached_end_stop |= r.spring_compression_m >= end_stop_m;
        }
    }
}

/// The pulls of a window: the ones still followed and the figures of the finished ones.
#[derive(Debug, Clone, Default)]
pub(super) struct Pulls {
    /// The pull in progress and the ended ones whose aftermath is not over, oldest first.
    open: Vec<Pull>,
    pub(super) end_stop_count: usize,
    pub(super) tension_peaks_n: Vec<f64>,
    pub(super) airspeed_dips_m_s: Vec<f64>,
}

impl Pulls {
    /// One sample; `started` and `ended` say whether a spring impulse starts or ends at it
    /// (the impulse detector's verdict), `end_stop_m` is the compression that counts as the
    /// stop.
    pub(super) fn push(&mut self, r: &Record, started: bool, ended: bool, end_stop_m: f64) {
        if ended && let Some(p) = self.open.iter_mut().rev().find(|p| p.ended_s.is_none()) {
            p.ended_s = Some(r.t_s);
        }
        while let Some(first) = self.open.first()
            && first
                .ended_s
                .is_some_and(|e| r.t_s - e >= PULL_AFTERMATH_S - 1e-9)
        {
            let p = self.open.remove(0);
            self.finish(&p);
        }
        if started {
            self.open.push(Pull {
                airspeed_start_m_s: r.airspeed_m_s,
                airspeed_min_m_s: f64::INFINITY,
                tension_max_n: 0.0,
                reached_end_stop: false,
                ended_s: None,
            });
        }
        for p in &mut self.open {
            p.take(r, end_stop_m);
        }
    }

    fn finish(&mut self, p: &Pull) {
        self.end_stop_count += usize::from(p.reached_end_stop);
        self.tension_peaks_n.push(p.tension_max_n);
        self.airspeed_dips_m_s
            .push(p.airspeed_start_m_s - p.airspeed_min_m_s);
    }

    /// The figures with every ended pull counted, its aftermath cut at the last sample (a pull
    /// still in progress is not counted, as its impulse is not).
    pub(super) fn finished(&self) -> Self {
        let mut all = Self {
            open: Vec::new(),
            ..self.clone()
        };
        for p in self.open.iter().filter(|p| p.ended_s.is_some()) {
            all.finish(p);
        }
        all
    }
}
