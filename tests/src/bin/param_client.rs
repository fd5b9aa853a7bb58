//! Test peer standing in for `ros2 param`: lists and gets the parameters of node `TARGET`
//! (first user argument, e.g. `/probe`) through the rcl_interfaces services (Enhanced
//! mapping), tries to set `a` to 7, and prints `LIST {json}`, `GET {json}`, `SET {json}`.

use std::time::Duration;

use anyhow::{anyhow, bail};
use folla_ros::ros2_client::{
    parameters::raw::{Parameter, ParameterValue as RawValue},
    rcl_interfaces::{
        GetParametersRequest, GetParametersResponse, ListParametersRequest, ListParametersResponse,
        SetParametersRequest, SetParametersResponse,
    },
    Name, ParameterValue, ServiceMapping, ServiceTypeName,
};
use folla_ros::{qos, run_node_with_args};
use folla_system_tests::TestParams;

/// Test peer standing in for `ros2 param`: list, get and set on node TARGET.
#[derive(clap::Parser)]
#[command(version)]
struct Cli {
    /// The node whose parameters to query, e.g. /probe.
    target: String,
}

fn main() -> std::process::ExitCode {
    run_node_with_args::<TestParams, Cli, _, _, anyhow::Error>(
        "param_client",
        |mut rt, cli| async move {
            let target = cli.target;
            let name = |s: &str| Name::new(&target, s).map_err(|e| anyhow!("{e}"));
            let (lq, gq, sq) = (
                name("list_parameters")?,
                name("get_parameters")?,
                name("set_parameters")?,
            );
            let node = rt.node_mut();
            let list = node
                .create_client::<ListParametersRequest, ListParametersResponse>(
                    ServiceMapping::Enhanced,
                    &lq,
                    &ServiceTypeName::new("rcl_interfaces", "ListParameters"),
                    qos::service(),
                    qos::service(),
                )
                .map_err(|e| anyhow!("{e}"))?;
            let get = node
                .create_client::<GetParametersRequest, GetParametersResponse>(
                    ServiceMapping::Enhanced,
                    &gq,
                    &ServiceTypeName::new("rcl_interfaces", "GetParameters"),
                    qos::service(),
                    qos::service(),
                )
                .map_err(|e| anyhow!("{e}"))?;
            let set = node
                .create_client::<SetParametersRequest, SetParametersResponse>(
                    ServiceMapping::Enhanced,
                    &sq,
                    &ServiceTypeName::new("rcl_interfaces", "SetParameters"),
                    qos::service(),
                    qos::service(),
                )
                .map_err(|e| anyhow!("{e}"))?;
            let work = async {
                list.wait_for_service(rt.node()).await;
                let l = list
                    .async_call_service(ListParametersRequest {
                        prefixes: vec![],
                        depth: 0,
                    })
                    .await
                    .map_err(|e| anyhow!("list: {e}"))?;
                println!("LIST {}", serde_json::json!(l.result.names));
                get.wait_for_service(rt.node()).await;
                let names = vec![
                    "a".to_string(),
                    "group.c".to_string(),
                    "use_sim_time".to_string(),
                ];
                let g = get
                    .async_call_service(GetParametersRequest {
                        names: names.clone(),
                    })
                    .await
                    .map_err(|e| anyhow!("get: {e}"))?;
                let vals: Vec<String> = g
                    .values
                    .into_iter()
                    .map(|v| format!("{:?}", ParameterValue::from(v)))
                    .collect();
                println!("GET {}", serde_json::json!(vals));
                set.wait_for_service(rt.node()).await;
                let s = set
                    .async_call_service(SetParametersRequest {
                        parameter: vec![Parameter {
                            name: "a".into(),
                            value: RawValue::from(ParameterValue::Integer(7)),
                        }],
                    })
                    .await
                    .map_err(|e| anyhow!("set: {e}"))?;
                let r: Vec<_> = s
                    .results
                    .iter()
                    .map(|r| serde_json::json!({"successful": r.successful, "reason": r.reason}))
                    .collect();
                println!("SET {}", serde_json::json!(r));
                anyhow::Ok(())
            };
            match tokio::time::timeout(Duration::from_secs(20), work).await {
                Ok(r) => r,
                Err(_) => bail!("parameter services of {target} did not answer within 20 s"),
            }
        },
    )
}
