//! Serving the typed parameters to `ros2 param` (list/get/describe) through ros2-client's
//! parameter services.
//!
//! Choice: **read-only**. Every folla parameter is fixed at start-up (the algorithms build
//! their data structures from them); `ros2 param set` is refused with a reason telling the
//! user to restart the node with `-p name:=value`. (`use_sim_time` is checked by ros2-client
//! itself and may be "set", but the node's [`crate::Clock`] keeps the start-up value.)

use std::collections::BTreeMap;

use ros2_client::{NodeOptions, ParameterValue};
use serde::Serialize;
use serde_yaml_ng::Value;

use crate::params::{flatten_value, USE_SIM_TIME};

/// One flattened parameter's value in ROS form; `None` for values ROS cannot hold (null).
pub fn to_parameter_value(v: &Value) -> Option<ParameterValue> {
    Some(match v {
        Value::Bool(b) => ParameterValue::Boolean(*b),
        Value::Number(n) if n.is_f64() => ParameterValue::Double(n.as_f64()?),
        Value::Number(n) => match n.as_i64() {
            Some(i) => ParameterValue::Integer(i),
            None => ParameterValue::Double(n.as_f64()?),
        },
        Value::String(s) => ParameterValue::String(s.clone()),
        Value::Sequence(s) => {
            if s.iter().all(Value::is_bool) && !s.is_empty() {
                ParameterValue::BooleanArray(s.iter().filter_map(Value::as_bool).collect())
            } else if s.iter().all(|e| e.is_i64()) && !s.is_empty() {
                ParameterValue::IntegerArray(s.iter().filter_map(Value::as_i64).collect())
            } else if s.iter().all(Value::is_number) && !s.is_empty() {
                ParameterValue::DoubleArray(s.iter().filter_map(Value::as_f64).collect())
            } else if s.iter().all(Value::is_string) {
                ParameterValue::StringArray(
                    s.iter()
                        .filter_map(|e| e.as_str().map(str::to_string))
                        .collect(),
                )
            } else {
                // Arrays of structs have no ROS parameter type: show them as YAML strings.
                ParameterValue::StringArray(
                    s.iter()
                        .map(|e| {
                            serde_yaml_ng::to_string(e)
                                .unwrap_or_default()
                                .trim()
                                .to_string()
                        })
                        .collect(),
                )
            }
        }
        Value::Null | Value::Mapping(_) => return None,
        Value::Tagged(t) => return to_parameter_value(&t.value),
    })
}

/// The struct's parameters as (dotted name, ROS value), sorted by name, with `use_sim_time`.
pub fn ros_parameters<P: Serialize>(
    params: &P,
    use_sim_time: bool,
) -> Vec<(String, ParameterValue)> {
    let flat = serde_yaml_ng::to_value(params)
        .map(|v| flatten_value(&v))
        .unwrap_or_default();
    let mut out: BTreeMap<String, ParameterValue> = flat
        .iter()
        .filter_map(|(k, v)| to_parameter_value(v).map(|pv| (k.clone(), pv)))
        .collect();
    out.entry(USE_SIM_TIME.to_string())
        .or_insert(ParameterValue::Boolean(use_sim_time));
    out.into_iter().collect()
}

/// Node options declaring `values` and refusing any change to them.
pub fn read_only_options(values: Vec<(String, ParameterValue)>) -> NodeOptions {
    let initial: BTreeMap<String, ParameterValue> = values.iter().cloned().collect();
    let mut opts = NodeOptions::new()
        .enable_rosout(true)
        .start_parameter_services(true);
    for (name, v) in values {
        opts = opts.declare_parameter(&name, v);
    }
    opts.parameter_validator(Box::new(
        move |name: &str, value: &ParameterValue| match initial.get(name) {
            Some(v) if v == value => Ok(()),
            _ => Err(format!(
                "folla parameters are read-only at run time; restart the node with \
                 `--ros-args -p {name}:=VALUE`"
            )),
        },
    ))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[derive(Serialize)]
    struct Inner {
        c: f64,
    }
    #[derive(Serialize)]
    struct P {
        a: i64,
        b: f64,
        s: String,
        flags: Vec<bool>,
        xs: Vec<f64>,
        names: Vec<String>,
        opt: Option<f64>,
        inner: Inner,
    }

    #[test]
    fn struct_flattens_to_typed_ros_parameters() {
        let p = P {
            a: 3,
            b: 2.0,
            s: "map".into(),
            flags: vec![true],
            xs: vec![1.0, 2.5],
            names: vec![],
            opt: None,
            inner: Inner { c: 0.5 },
        };
        let v: BTreeMap<_, _> = ros_parameters(&p, true).into_iter().collect();
        assert_eq!(v["a"], ParameterValue::Integer(3));
        assert_eq!(v["b"], ParameterValue::Double(2.0));
        assert_eq!(v["s"], ParameterValue::String("map".into()));
        assert_eq!(v["flags"], ParameterValue::BooleanArray(vec![true]));
        assert_eq!(v["xs"], ParameterValue::DoubleArray(vec![1.0, 2.5]));
        assert_eq!(v["names"], ParameterValue::StringArray(vec![]));
        assert_eq!(v["inner.c"], ParameterValue::Double(0.5));
        assert_eq!(v["use_sim_time"], ParameterValue::Boolean(true));
        assert!(!v.contains_key("opt"));
    }
}
