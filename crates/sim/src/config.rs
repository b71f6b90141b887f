//! Every simulation parameter, with documented defaults.

use crate::error::{Error, Result};
use declutter_geom::{ObjIdx, Scene};
pub use declutter_plan::Motion;
use declutter_plan::{Plan, DEFAULT_CLEARANCE};
use serde::{Deserialize, Serialize};

/// Simulation parameters. All fields have defaults; a JSON or TOML file may override any
/// subset (unknown fields are rejected).
///
/// The defaults are calibrated so that one relocation cycle (approach, grasp, carry out to the
/// bin, release, return) on a paper-sized scene costs about 28 s, as each extra relocation adds
/// ≈ 28 s to the baseline's total time in the paper's Table II.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct SimConfig {
    /// Physics time step, s (default 1/60).
    pub dt: f64,
    /// Coulomb friction coefficient between objects and the table (default 0.4).
    pub table_friction: f64,
    /// Gravity used by the table friction model, m/s² (default 9.81). The world itself is
    /// top-down with zero gravity.
    pub gravity: f64,
    /// Friction coefficient between colliding objects and between objects and walls
    /// (default 0.3).
    pub contact_friction: f64,
    /// Areal density of the objects, kg/m² (default 200: a 4.25 cm disc weighs ≈ 0.28 kg).
    pub density: f64,
    /// Gripper cruise speed, m/s (default 0.1).
    pub gripper_speed: f64,
    /// Gripper acceleration and deceleration limit, m/s² (default 0.2).
    pub gripper_accel: f64,
    /// Time the gripper dwells to grasp an object, s (default 11).
    pub grasp_time: f64,
    /// Time the gripper dwells to release an object into the bin, s (default 9).
    pub release_time: f64,
    /// Distance of the drop bin beyond `home`, away from the table, m (default 0.25).
    pub bin_offset: f64,
    /// A contact moves an object when it displaces it by more than this, m (default 0.002).
    pub collision_threshold: f64,
    /// A contact starts when the gap between two discs falls below this, m (default 0.0005).
    pub contact_tolerance: f64,
    /// A contact ends only when the gap grows beyond this, m (default 0.005), so a push that
    /// chatters on and off counts once.
    pub contact_release: f64,
    /// When an episode fails for want of time (default `{"scaled": 900}`: 900 s plus an
    /// allowance for each object the plan fetches; `{"fixed": S}`: S seconds whatever the
    /// plan; see [`SimConfig::episode_time_limit`]).
    pub time_limit: TimeLimit,
    /// How the gripper moves (default `routed`, every move planned in the perceived state;
    /// `paper` reproduces the paper's experiment).
    pub motion: Motion,
    /// Routed motion keeps this far from every kept object, m (default
    /// [`declutter_plan::DEFAULT_CLEARANCE`], 0.003); where no path has it, the router tries
    /// half, a quarter, then zero. Replanning plans with it too.
    pub clearance: f64,
    /// Run the planner again on the perceived state after each relocation and continue with
    /// its first relocation (default false).
    pub replan: bool,
    /// Skip Rapier's step wherever nothing can interact — every object asleep and the
    /// gripper, with what it holds, standing still or clear of everything (default true;
    /// see the simulation chapter). Off, every step is simulated: for debugging, and for
    /// checking that the skipping changes no metric.
    pub fast_forward: bool,
}

impl Default for SimConfig {
    fn default() -> Self {
        SimConfig {
            dt: 1.0 / 60.0,
            table_friction: 0.4,
            gravity: 9.81,
            contact_friction: 0.3,
            density: 200.0,
            gripper_speed: 0.1,
            gripper_accel: 0.2,
            grasp_time: 11.0,
            release_time: 9.0,
            bin_offset: 0.25,
            collision_threshold: 0.002,
            contact_tolerance: 0.0005,
            contact_release: 0.005,
            time_limit: TimeLimit::default(),
            motion: Motion::Routed,
            clearance: DEFAULT_CLEARANCE,
            replan: false,
            fast_forward: true,
        }
    }
}

/// An episode's time limit: scaled with the plan or fixed.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case", deny_unknown_fields)]
pub enum TimeLimit {
    /// This many seconds plus 4 (`CYCLE_ALLOWANCE`) times each fetch cycle's unhindered
    /// duration (the default, 900 s).
    Scaled(f64),
    /// This many seconds, whatever the plan.
    Fixed(f64),
}

impl TimeLimit {
    /// The seconds given (the whole limit when fixed, its base when scaled).
    pub fn seconds(self) -> f64 {
        match self {
            TimeLimit::Scaled(s) | TimeLimit::Fixed(s) => s,
        }
    }
}

impl Default for TimeLimit {
    fn default() -> Self {
        TimeLimit::Scaled(900.0)
    }
}

/// How many times its unhindered duration a fetch cycle may take before the episode's
/// time limit ends it (see [`SimConfig::episode_time_limit`]).
pub(crate) const CYCLE_ALLOWANCE: f64 = 4.0;

impl SimConfig {
    /// Where relocated objects (and at the end the target) are dropped: `bin_offset`
    /// beyond `home`, away from the open side `home` faces.
    pub fn bin_position(&self, scene: &Scene) -> nalgebra::Point2<f64> {
        crate::legs::bin_position(scene, self)
    }

    /// The simulated time (s) after which an episode of `plan` on `scene` fails:
    /// the [`TimeLimit`]'s seconds, plus (when scaled) 4 (`CYCLE_ALLOWANCE`) times the
    /// unhindered duration of each fetch cycle the plan has — the relocations and the
    /// target: grasp and release dwells and the straight way from `home` to the object,
    /// to the bin and back at cruise speed. So a plan of many relocations, or a scene whose
    /// `home` is far away, gets time in proportion (with `replan`, the first plan's cycles).
    pub fn episode_time_limit(&self, scene: &Scene, plan: &Plan) -> f64 {
        self.limit_for(scene, &plan.relocations)
    }

    /// The time limit of an episode driven object by object ([`crate::Retrieval`]): as
    /// [`SimConfig::episode_time_limit`] for a plan that relocated every obstacle (the most
    /// any driver can relocate), so no order of relocations is cut short by the limit
    /// before it could finish.
    pub fn task_time_limit(&self, scene: &Scene) -> f64 {
        let target = scene.target();
        let all: Vec<ObjIdx> = scene.indices().filter(|&i| i != target).collect();
        self.limit_for(scene, &all)
    }

    /// The limit for fetch cycles of `relocations` and then the target.
    fn limit_for(&self, scene: &Scene, relocations: &[ObjIdx]) -> f64 {
        let base = match self.time_limit {
            TimeLimit::Fixed(s) => return s,
            TimeLimit::Scaled(s) => s,
        };
        let home = scene.home();
        let cycles: f64 = relocations
            .iter()
            .chain([&scene.target()])
            .map(|&o| {
                let way = 2.0 * (scene.centre(o) - home).norm() + 2.0 * self.bin_offset;
                self.grasp_time + self.release_time + way / self.gripper_speed
            })
            .sum();
        base + CYCLE_ALLOWANCE * cycles
    }

    /// Parse a JSON override (any subset of the fields).
    ///
    /// # Errors
    /// [`Error::Config`] for malformed JSON or unknown fields, [`Error::ConfigValue`] for
    /// out-of-range values.
    pub fn from_json(text: &str) -> Result<SimConfig> {
        let c: SimConfig = serde_json::from_str(text).map_err(|e| Error::Config(e.to_string()))?;
        c.validate()?;
        Ok(c)
    }

    /// Parse a TOML override (any subset of the fields).
    ///
    /// # Errors
    /// As [`SimConfig::from_json`].
    pub fn from_toml(text: &str) -> Result<SimConfig> {
        let c: SimConfig =
            toml::from_str(text).map_err(|e| Error::Config(e.to_string().replace('\n', " ")))?;
        c.validate()?;
        Ok(c)
    }

    /// Check every value's range.
    ///
    /// # Errors
    /// [`Error::ConfigValue`] naming the first bad field.
    pub fn validate(&self) -> Result<()> {
        let pos: [(&'static str, f64); 11] = [
            ("contact_release", self.contact_release),
            ("dt", self.dt),
            ("gravity", self.gravity),
            ("density", self.density),
            ("gripper_speed", self.gripper_speed),
            ("gripper_accel", self.gripper_accel),
            ("bin_offset", self.bin_offset),
            ("collision_threshold", self.collision_threshold),
            ("contact_tolerance", self.contact_tolerance),
            ("time_limit", self.time_limit.seconds()),
            ("table_friction", self.table_friction),
        ];
        for (field, value) in pos {
            if !value.is_finite() || value <= 0.0 {
                return Err(Error::ConfigValue {
                    field,
                    problem: "must be a finite number > 0",
                    value,
                });
            }
        }
        for (field, value) in [
            ("grasp_time", self.grasp_time),
            ("release_time", self.release_time),
            ("contact_friction", self.contact_friction),
            ("clearance", self.clearance),
        ] {
            if !value.is_finite() || value < 0.0 {
                return Err(Error::ConfigValue {
                    field,
                    problem: "must be a finite number >= 0",
                    value,
                });
            }
        }
        if self.contact_release < self.contact_tolerance {
            return Err(Error::ConfigValue {
                field: "contact_release",
                problem: "must be >= contact_tolerance",
                value: self.contact_release,
            });
        }
        if self.dt > 0.1 {
            return Err(Error::ConfigValue {
                field: "dt",
                problem: "must be at most 0.1 s",
                value: self.dt,
            });
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use declutter_plan::{Planner, PlannerKind};

    fn scene(home_y: f64) -> Scene {
        Scene::from_json(&format!(
            r#"{{ "name": "t", "table": {{ "width": 0.5, "depth": 0.5, "open": ["bottom"] }},
                 "gripper": {{ "radius": 0.02, "home": [0.25, {home_y}] }},
                 "objects": [ {{ "id": "t", "pos": [0.25, 0.4], "radius": 0.02, "target": true }},
                              {{ "id": "a", "pos": [0.25, 0.3], "radius": 0.04 }},
                              {{ "id": "b", "pos": [0.15, 0.3], "radius": 0.04 }},
                              {{ "id": "c", "pos": [0.35, 0.3], "radius": 0.04 }} ] }}"#
        ))
        .unwrap()
    }

    #[test]
    fn the_time_limit_grows_with_each_fetch_cycle_and_the_way_home() {
        let cfg = SimConfig::default();
        let near = scene(-0.05);
        let plan = PlannerKind::Baseline.plan(&near).unwrap();
        assert_eq!(plan.relocations.len(), 1);
        // Two cycles (a, then the target): dwells 20 s each plus the way there and back.
        let cycle = |o: &str| {
            let d = (near.centre(near.find(o).unwrap()) - near.home()).norm();
            20.0 + (2.0 * d + 0.5) / 0.1
        };
        let want = 900.0 + CYCLE_ALLOWANCE * (cycle("a") + cycle("t"));
        assert!((cfg.episode_time_limit(&near, &plan) - want).abs() < 1e-9);
        // A kilometre away: the limit covers the 4 km of travel.
        let far = scene(-1000.0);
        let plan = PlannerKind::Baseline.plan(&far).unwrap();
        assert!(cfg.episode_time_limit(&far, &plan) > 4.0 * 4000.0 / 0.1);
        // Fixed: as given.
        let fixed = SimConfig {
            time_limit: TimeLimit::Fixed(5.0),
            ..cfg
        };
        assert_eq!(fixed.episode_time_limit(&far, &plan), 5.0);
    }
}
