//! The aircraft: the 6-DOF rigid-body glider (the default plant) and the paper's control-design
//! model (eqs. 1-8) as the simplified plant. Both take the paper's inputs (aileron u_phi,
//! elevator u_theta, thrust u_m) and expose the same kinematic state through [`Plant`], so that
//! the simulation, the sensors and the controller treat them alike.

pub mod actuators;
pub mod aero;
pub mod params;
pub mod plant;
pub mod simplified;

pub use params::{
    AeroParams, AircraftParams, AirframeParams, PropulsionParams, ServoParams, SpoilerParams,
};
pub use plant::{AirframeState, Plant, PlantKind, PlantLoads, STALL_BLEND_THRESHOLD};
pub use simplified::{SimplifiedAircraft, SimplifiedParams, SimplifiedState};

use crate::error::ParamError;
use crate::frames::{G_M_S2, Quat, Vec3, quat_from_rotation_vector};
use crate::measurements::ControlInputs;
use actuators::{Propulsion, Servo, Spoiler};
use aero::{AeroLoads, AeroModel};
use nalgebra::Matrix3;

/// Kinematic state of a rigid aircraft in NED / body FRD.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RigidBodyState {
    /// Position of the centre of gravity in NED (m).
    pub position_ned_m: Vec3,
    /// Velocity over ground in NED (m/s).
    pub velocity_ned_m_s: Vec3,
    /// Attitude: rotates body vectors into NED.
    pub q_ned_from_body: Quat,
    /// Body rates (p, q, r) (rad/s).
    pub omega_body_rad_s: Vec3,
}

/// Gravity in NED (m/s^2).
pub fn gravity_ned_m_s2() -> Vec3 {
    Vec3::new(0.0, 0.0, G_M_S2)
}

/// The 6-DOF glider: rigid body, aerodynamics, servos and propulsion.
#[derive(Debug, Clone)]
pub struct SixDofAircraft {
    params: AircraftParams,
    aero: AeroModel,
    inertia: Matrix3<f64>,
    inertia_inv: Matrix3<f64>,
    aileron: Servo,
    elevator: Servo,
    propulsion: Propulsion,
    spoiler: Spoiler,
    pub state: RigidBodyState,
    thrust_n: f64,
    loads: AeroLoads,
    /// The specific force of the last step in NED (m/s^2) and the attitude it is read in: an
    /// accelerometer's reading is their rotation into body axes, taken when it is asked for
    /// (at the controller's rate, not every physics step).
    specific_force_ned_m_s2: Vec3,
    specific_force_attitude: Quat,
}

impl SixDofAircraft {
    /// A glider at rest with the given state; `dt_s` fixes the exact discretisation of the lags.
    pub fn new(
        params: &AircraftParams,
        state: RigidBodyState,
        dt_s: f64,
    ) -> Result<Self, ParamError> {
        params.validate()?;
        let a = &params.airframe;
        let inertia = Matrix3::new(
            a.ixx_kg_m2,
            0.0,
            -a.ixz_kg_m2,
            0.0,
            a.iyy_kg_m2,
            0.0,
            -a.ixz_kg_m2,
            0.0,
            a.izz_kg_m2,
        );
        let inertia_inv = inertia.try_inverse().ok_or_else(|| {
            ParamError::new(
                "aircraft.airframe.ixz_kg_m2",
                a.ixz_kg_m2,
                "an invertible inertia tensor",
            )
        })?;
        Ok(Self {
            params: params.clone(),
            aero: AeroModel::new(params),
            inertia,
            inertia_inv,
            aileron: Servo::new(&params.aileron_servo, dt_s),
            elevator: Servo::new(&params.elevator_servo, dt_s),
            propulsion: Propulsion::new(&params.propulsion, dt_s),
            spoiler: Spoiler::new(&params.spoiler),
            state,
            thrust_n: 0.0,
            loads: AeroLoads::default(),
            specific_force_ned_m_s2: -gravity_ned_m_s2(),
            specific_force_attitude: state.q_ned_from_body,
        })
    }

    pub fn params(&self) -> &AircraftParams {
        &self.params
    }

    pub fn mass_kg(&self) -> f64 {
        self.params.airframe.mass_kg
    }

    pub fn aero_model(&self) -> &AeroModel {
        &self.aero
    }

    /// Air-relative velocity in body axes for the given wind (NED).
    #[inline]
    pub fn air_velocity_body_m_s(&self, wind_ned_m_s: &Vec3) -> Vec3 {
        self.state
            .q_ned_from_body
            .inverse_transform_vector(&(self.state.velocity_ned_m_s - wind_ned_m_s))
    }

    /// Advances the servos and the throttle by one step toward the commands.
    #[inline]
    pub fn actuate(&mut self, inputs: &ControlInputs, dt_s: f64) {
        self.aileron.step(inputs.aileron_rad, dt_s);
        self.elevator.step(inputs.elevator_rad, dt_s);
        self.propulsion
            .step(inputs.thrust_n, self.loads.airspeed_m_s);
        self.spoiler.step(inputs.spoiler, dt_s);
    }

    /// Aerodynamic and propulsive force (NED, N, without gravity) and moment (body, N m) at the
    /// current state in the given wind; also stores the aerodynamic state for logging.
    #[inline]
    pub fn loads(&mut self, wind_ned_m_s: &Vec3) -> (Vec3, Vec3) {
        let v_air = self.air_velocity_body_m_s(wind_ned_m_s);
        self.loads = self.aero.loads(
            &v_air,
            &self.state.omega_body_rad_s,
            self.aileron.position_rad(),
            self.elevator.position_rad(),
            self.spoiler.position(),
        );
        // The pitot reads the flow along the body x axis; the propeller sees the same.
        self.thrust_n = self.propulsion.thrust_n(v_air.x);
        let force_body = self.loads.force_body_n + Vec3::new(self.thrust_n, 0.0, 0.0);
        (
            self.state.q_ned_from_body.transform_vector(&force_body),
            self.loads.moment_body_n_m,
        )
    }

    /// One semi-implicit Euler step of the free rigid body: velocities from the forces at the
    /// current state, then positions and attitude (exact quaternion exponential) with the new
    /// velocities. `force_ned_n` holds every non-gravitational force (aero, thrust, tether).
    #[inline]
    pub fn integrate(&mut self, force_ned_n: &Vec3, moment_body_n_m: &Vec3, dt_s: f64) {
        let m = self.params.airframe.mass_kg;
        let s = &mut self.state;
        let accel_ned = force_ned_n / m + gravity_ned_m_s2();
        let omega = s.omega_body_rad_s;
        let omega_dot = self.inertia_inv * (moment_body_n_m - omega.cross(&(self.inertia * omega)));
        s.velocity_ned_m_s += accel_ned * dt_s;
        s.omega_body_rad_s += omega_dot * dt_s;
        s.position_ned_m += s.velocity_ned_m_s * dt_s;
        s.q_ned_from_body *= quat_from_rotation_vector(&(s.omega_body_rad_s * dt_s));
        // Renormalise to keep |q| = 1 to machine precision over millions of steps.
        s.q_ned_from_body.renormalize_fast();
        self.specific_force_ned_m_s2 = force_ned_n / m;
        self.specific_force_attitude = s.q_ned_from_body;
    }

    /// Holds the aircraft on the launcher: the cradle imposes position, velocity, attitude and
    /// the acceleration `accel_ned_m_s2`, which is what the IMU then measures.
    pub fn constrain(
        &mut self,
        position_ned_m: Vec3,
        velocity_ned_m_s: Vec3,
        accel_ned_m_s2: Vec3,
        q_ned_from_body: Quat,
    ) {
        self.state = RigidBodyState {
            position_ned_m,
            velocity_ned_m_s,
            q_ned_from_body,
            omega_body_rad_s: Vec3::zeros(),
        };
        self.specific_force_ned_m_s2 = accel_ned_m_s2 - gravity_ned_m_s2();
        self.specific_force_attitude = q_ned_from_body;
    }

    /// Specific force in body axes of the last step (m/s^2), what an accelerometer reads.
    pub fn specific_force_body_m_s2(&self) -> Vec3 {
        self.specific_force_attitude
            .inverse_transform_vector(&self.specific_force_ned_m_s2)
    }

    /// Aerodynamic state of the last load evaluation.
    pub fn aero_state(&self) -> &AeroLoads {
        &self.loads
    }

    /// Pitot airspeed: the air-relative velocity along body x (m/s).
    pub fn pitot_airspeed_m_s(&self, wind_ned_m_s: &Vec3) -> f64 {
        self.air_velocity_body_m_s(wind_ned_m_s).x
    }

    /// Thrust of the last load evaluation (N).
    pub fn thrust_n(&self) -> f64 {
        self.thrust_n
    }

    /// Aileron and elevator deflections (rad).
    pub fn surfaces_rad(&self) -> (f64, f64) {
        (self.aileron.position_rad(), self.elevator.position_rad())
    }

    /// Spoiler deflection (fraction of its travel, 0 to 1).
    pub fn spoiler(&self) -> f64 {
        self.spoiler.position()
    }

    /// Kinetic (translational and rotational) plus potential energy (J), for invariance tests.
    pub fn mechanical_energy_j(&self) -> f64 {
        let m = self.params.airframe.mass_kg;
        let s = &self.state;
        let w = s.omega_body_rad_s;
        0.5 * m * s.velocity_ned_m_s.norm_squared() + 0.5 * w.dot(&(self.inertia * w))
            - m * G_M_S2 * s.position_ned_m.z
    }
}
