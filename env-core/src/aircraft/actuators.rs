//! Actuators: control-surface servos and the propeller/motor.

use super::params::{PropulsionParams, ServoParams, SpoilerParams};

/// Exact discrete gain of a first-order lag over one step: 1 - exp(-dt / tau) (1 for tau = 0).
fn lag_gain(dt_s: f64, tau_s: f64) -> f64 {
    if tau_s <= 0.0 {
        1.0
    } else {
        1.0 - (-dt_s / tau_s).exp()
    }
}

/// A servo: optional first-order lag, then second order with rate and position limits
/// (RC servo models: docs/model.md, "Sources of the parameters"), advanced with semi-implicit
/// Euler.
#[derive(Debug, Clone, PartialEq)]
pub struct Servo {
    p: ServoParams,
    lag_gain: f64,
    /// The second-order loop's gains, omega_n^2 (1/s^2) and 2 zeta omega_n (1/s), worked out
    /// once: the same products as written out in the step, so bitwise the same.
    stiffness_1_s2: f64,
    damping_1_s: f64,
    lagged_command_rad: f64,
    position_rad: f64,
    rate_rad_s: f64,
}

impl Servo {
    pub fn new(p: &ServoParams, dt_s: f64) -> Self {
        Self {
            p: p.clone(),
            lag_gain: lag_gain(dt_s, p.lag_time_constant_s),
            stiffness_1_s2: p.natural_frequency_rad_s * p.natural_frequency_rad_s,
            damping_1_s: 2.0 * p.damping_ratio * p.natural_frequency_rad_s,
            lagged_command_rad: 0.0,
            position_rad: 0.0,
            rate_rad_s: 0.0,
        }
    }

    /// Advances by `dt_s` toward `command_rad`; returns the deflection.
    #[inline]
    pub fn step(&mut self, command_rad: f64, dt_s: f64) -> f64 {
        let lim = self.p.position_limit_rad;
        self.lagged_command_rad +=
            self.lag_gain * (command_rad.clamp(-lim, lim) - self.lagged_command_rad);
        let accel = self.stiffness_1_s2 * (self.lagged_command_rad - self.position_rad)
            - self.damping_1_s * self.rate_rad_s;
        let rl = self.p.rate_limit_rad_s;
        self.rate_rad_s = (self.rate_rad_s + accel * dt_s).clamp(-rl, rl);
        self.position_rad += self.rate_rad_s * dt_s;
        if self.position_rad.abs() >= lim {
            self.position_rad = self.position_rad.clamp(-lim, lim);
            self.rate_rad_s = 0.0;
        }
        self.position_rad
    }

    pub fn position_rad(&self) -> f64 {
        self.position_rad
    }

    /// Puts the servo at rest at `position_rad`.
    pub fn set_position(&mut self, position_rad: f64) {
        self.position_rad = position_rad;
        self.lagged_command_rad = position_rad;
        self.rate_rad_s = 0.0;
    }
}

/// The spoiler's actuator: the deflection (a fraction of the travel) moves toward the command,
/// clamped to [0, 1], at most at the rate limit (a servo whose own dynamics, 40 rad/s, are fast
/// against the panel's travel time).
#[derive(Debug, Clone, PartialEq)]
pub struct Spoiler {
    rate_1_s: f64,
    position: f64,
}

impl Spoiler {
    pub fn new(p: &SpoilerParams) -> Self {
        Self {
            rate_1_s: p.rate_1_s,
            position: 0.0,
        }
    }

    /// Advances by `dt_s` toward `command` (clamped to [0, 1]); returns the deflection.
    #[inline]
    pub fn step(&mut self, command: f64, dt_s: f64) -> f64 {
        let max_step = self.rate_1_s * dt_s;
        self.position += (command.clamp(0.0, 1.0) - self.position).clamp(-max_step, max_step);
        self.position
    }

    pub fn position(&self) -> f64 {
        self.position
    }
}

/// The thrust commands the motor controller takes (N): the paper's u_m range, 0..20 N
/// [PAPER Table II]. A command above what the motor gives saturates on the motor.
pub const THRUST_COMMAND_RANGE_N: [f64; 2] = [0.0, 20.0];

/// Propeller and motor. The controller commands a thrust u_m (N, the paper's input, within
/// [`THRUST_COMMAND_RANGE_N`]); the motor follows it behind a first-order lag and delivers it
/// as long as it can: T = min(u_m, T_s (1 - (V / V0)^2), P / V) (docs/model.md, "Aircraft":
/// the full-throttle thrust falls with airspeed, Beard & McLain 1st ed., and the shaft power
/// bounds it), never negative (a freewheeling propeller).
#[derive(Debug, Clone, PartialEq)]
pub struct Propulsion {
    p: PropulsionParams,
    lag_gain: f64,
    /// The lagged command (N).
    command_n: f64,
}

impl Propulsion {
    pub fn new(p: &PropulsionParams, dt_s: f64) -> Self {
        Self {
            p: p.clone(),
            lag_gain: lag_gain(dt_s, p.lag_time_constant_s),
            command_n: 0.0,
        }
    }

    /// Advances the motor toward `command_n` and returns the thrust (N) at `airspeed_m_s`.
    #[inline]
    pub fn step(&mut self, command_n: f64, airspeed_m_s: f64) -> f64 {
        let [lo, hi] = THRUST_COMMAND_RANGE_N;
        self.command_n += self.lag_gain * (command_n.clamp(lo, hi) - self.command_n);
        self.thrust_n(airspeed_m_s)
    }

    /// Thrust (N) at the current command and `airspeed_m_s`.
    #[inline]
    pub fn thrust_n(&self, airspeed_m_s: f64) -> f64 {
        self.command_n.min(self.p.available_thrust_n(airspeed_m_s))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn servo_tracks_and_respects_limits() {
        let dt = 1e-3;
        let mut s = Servo::new(&ServoParams::default(), dt);
        let mut max_rate: f64 = 0.0;
        let mut last = 0.0;
        for _ in 0..1000 {
            let pos = s.step(0.1, dt);
            max_rate = max_rate.max((pos - last).abs() / dt);
            last = pos;
        }
        assert!(
            (s.position_rad() - 0.1).abs() < 1e-4,
            "settles on the command"
        );
        assert!(
            max_rate <= ServoParams::default().rate_limit_rad_s + 1e-9,
            "rate limit {max_rate}"
        );
        for _ in 0..2000 {
            s.step(5.0, dt);
        }
        assert!(
            (s.position_rad() - ServoParams::default().position_limit_rad).abs() < 1e-12,
            "position limit"
        );
    }

    #[test]
    fn servo_lag_slows_the_response() {
        let dt = 1e-3;
        let fast = ServoParams::default();
        let slow = ServoParams {
            lag_time_constant_s: 0.3,
            ..ServoParams::default()
        };
        let (mut a, mut b) = (Servo::new(&fast, dt), Servo::new(&slow, dt));
        for _ in 0..300 {
            a.step(0.1, dt);
            b.step(0.1, dt);
        }
        // After one lag time constant the lagged servo is near 1 - 1/e of the step.
        assert!(a.position_rad() > 0.099);
        assert!(
            (b.position_rad() / 0.1 - (1.0 - (-1.0f64).exp())).abs() < 0.1,
            "{}",
            b.position_rad()
        );
    }

    #[test]
    fn the_spoiler_moves_at_its_rate_within_its_travel() {
        let p = SpoilerParams::default();
        let dt = 1e-3;
        let mut s = Spoiler::new(&p);
        assert_eq!(
            s.step(0.0, dt),
            0.0,
            "retracted by default, and stays so at 0"
        );
        // Full travel at 4 /s takes 0.25 s: half-way at 0.125 s.
        for _ in 0..125 {
            s.step(5.0, dt);
        }
        assert!((s.position() - 0.5).abs() < 1e-9, "{}", s.position());
        for _ in 0..200 {
            s.step(5.0, dt);
        }
        assert_eq!(
            s.position(),
            1.0,
            "a command beyond the travel stops at full"
        );
        for _ in 0..10 {
            s.step(0.98, dt);
        }
        assert!(
            (s.position() - 0.98).abs() < 1e-12,
            "settles on a command within a step"
        );
        for _ in 0..1000 {
            s.step(-3.0, dt);
        }
        assert_eq!(s.position(), 0.0, "a negative command retracts it");
    }

    #[test]
    fn the_command_is_delivered_up_to_what_the_motor_gives_at_the_airspeed() {
        let p = PropulsionParams::default();
        let mut m = Propulsion::new(&p, 1e-3);
        for _ in 0..2000 {
            m.step(100.0, 0.0);
        }
        // Any command beyond the motor saturates on it: T_s = 14 N static.
        assert!((m.thrust_n(0.0) - 14.0).abs() < 1e-9, "{}", m.thrust_n(0.0));
        // At 13 m/s the motor gives T_s (1 - (13/30)^2) = 11.37 N.
        let available = 14.0 * (1.0 - (13.0f64 / 30.0).powi(2));
        assert!((m.thrust_n(13.0) - available).abs() < 1e-9);
        assert_eq!(m.thrust_n(31.0), 0.0, "no negative thrust");
        // Below it the command is the thrust: no fixed loss.
        for _ in 0..2000 {
            m.step(5.0, 13.0);
        }
        assert!((m.thrust_n(13.0) - 5.0).abs() < 1e-9);
        for _ in 0..2000 {
            m.step(-5.0, 13.0);
        }
        assert!(m.thrust_n(13.0).abs() < 1e-9, "a negative command is 0");
    }

    #[test]
    fn the_shaft_power_bounds_the_thrust_and_the_command_range_is_the_papers() {
        // With the defaults T V peaks at 161 W (17 m/s), below the 290 W: a stronger motor
        // shows the cap.
        let p = PropulsionParams {
            static_thrust_n: 40.0,
            ..PropulsionParams::default()
        };
        let mut m = Propulsion::new(&p, 1e-3);
        for _ in 0..2000 {
            m.step(100.0, 16.0);
        }
        // The command stops at the paper's 20 N ...
        assert!((m.thrust_n(0.0) - 20.0).abs() < 1e-9);
        // ... and 20 N at 16 m/s would be 320 W: the cap gives 290 / 16.
        assert!((m.thrust_n(16.0) - 290.0 / 16.0).abs() < 1e-9);
        let d = PropulsionParams::default();
        let peak = (1..300)
            .map(|k| {
                let v = 0.1 * k as f64;
                v * d.available_thrust_n(v)
            })
            .fold(0.0, f64::max);
        assert!(peak < 0.6 * d.max_power_w, "{peak}");
    }
}
