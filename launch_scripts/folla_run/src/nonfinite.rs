//! A check on what the cores publish: no NaN or infinity may reach another node. The nodes
//! refuse such values at their inputs; this counts them at the outputs, where a long run (the
//! soak) asserts there are none.

use folla_controller::{CmdVel, ControllerOutput};
use folla_msgs::geometry_msgs::{Point, Pose, Twist, Vector3};
use folla_perception::PerceptionOutput;
use folla_planner::PlannerOutput;

/// Outputs that carried a NaN or an infinity, per topic, and the first one seen.
#[derive(Debug, Clone, Default, PartialEq, serde::Serialize)]
pub struct NonFinite {
    pub cmd_vel: u64,
    pub plan: u64,
    pub obstacles: u64,
    /// "<topic> at t = … s" of the first.
    pub first: Option<String>,
}

impl NonFinite {
    /// No output carried a non-finite value.
    pub fn is_clean(&self) -> bool {
        self.cmd_vel + self.plan + self.obstacles == 0
    }

    pub fn controller(&mut self, t: f64, out: &ControllerOutput) {
        if let ControllerOutput::Cmd(cmd) = out {
            let twist = match cmd {
                CmdVel::Plain(m) => m,
                CmdVel::Stamped(m) => &m.twist,
            };
            if !twist_finite(twist) {
                self.cmd_vel += 1;
                self.note("/cmd_vel", t);
            }
        }
    }

    pub fn planner(&mut self, t: f64, out: &PlannerOutput) {
        if let PlannerOutput::Plan(path) = out {
            if !path.poses.iter().all(|p| pose_finite(&p.pose)) {
                self.plan += 1;
                self.note("/plan", t);
            }
        }
    }

    pub fn perception(&mut self, t: f64, out: &PerceptionOutput) {
        if let PerceptionOutput::Obstacles(m) = out {
            let ok = m.obstacles.iter().all(|o| {
                point_finite(&o.position) && vector_finite(&o.velocity) && o.radius.is_finite()
            });
            if !ok {
                self.obstacles += 1;
                self.note("/obstacles", t);
            }
        }
    }

    fn note(&mut self, topic: &str, t: f64) {
        self.first
            .get_or_insert_with(|| format!("{topic} at t = {t:.2} s"));
    }
}

fn point_finite(p: &Point) -> bool {
    p.x.is_finite() && p.y.is_finite() && p.z.is_finite()
}

fn vector_finite(v: &Vector3) -> bool {
    v.x.is_finite() && v.y.is_finite() && v.z.is_finite()
}

fn twist_finite(t: &Twist) -> bool {
    vector_finite(&t.linear) && vector_finite(&t.angular)
}

fn pose_finite(p: &Pose) -> bool {
    let q = &p.orientation;
    point_finite(&p.position) && [q.x, q.y, q.z, q.w].iter().all(|c| c.is_finite())
}

#[cfg(test)]
mod tests {
    use super::*;
    use folla_msgs::nav_msgs::Path;

    #[test]
    fn counts_nan_commands_and_plans_only() {
        let mut n = NonFinite::default();
        let mut cmd = Twist::default();
        n.controller(1.0, &ControllerOutput::Cmd(CmdVel::Plain(cmd)));
        assert!(n.is_clean());
        cmd.angular.z = f64::NAN;
        n.controller(2.0, &ControllerOutput::Cmd(CmdVel::Plain(cmd)));
        let mut path = Path::default();
        path.poses.push(Default::default());
        n.planner(3.0, &PlannerOutput::Plan(path.clone()));
        assert_eq!(n.plan, 0);
        path.poses[0].pose.position.y = f64::INFINITY;
        n.planner(4.0, &PlannerOutput::Plan(path));
        assert_eq!((n.cmd_vel, n.plan, n.obstacles), (1, 1, 0));
        assert_eq!(n.first.as_deref(), Some("/cmd_vel at t = 2.00 s"));
        assert!(!n.is_clean());
    }
}
