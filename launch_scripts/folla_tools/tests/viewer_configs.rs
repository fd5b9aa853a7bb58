//! The viewer configurations shipped in docs/ name only topics that exist: the RViz2 config
//! (`docs/rviz/folla.rviz`, YAML) against the topic, service and action tables of
//! docs/interfaces.md, the Foxglove layout (`docs/foxglove/folla.json`) against the channels
//! the recorder writes into run.mcap ([`CONTRACT_TOPICS`]). Both must also show what they
//! promise: the map, the plan and every node's `~/markers`, the Nav2 goal tool, v/ω plots and
//! the diagnostics.

use folla_tools::topics::CONTRACT_TOPICS;
use serde_json::Value as Json;
use serde_yaml_ng::Value as Yaml;
use std::collections::BTreeSet;
use std::path::PathBuf;

fn repo_file(rel: &str) -> String {
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../..")
        .join(rel);
    std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

/// Every `/name` in backticks in the rows of the Topics, Services and Actions tables.
fn interface_names() -> BTreeSet<String> {
    let doc = repo_file("docs/interfaces.md");
    let mut names = BTreeSet::new();
    let mut section = "";
    for line in doc.lines() {
        if let Some(h) = line.strip_prefix("## ") {
            section = h.trim();
            continue;
        }
        if !matches!(section, "Topics" | "Services" | "Actions") || !line.starts_with('|') {
            continue;
        }
        for (i, span) in line.split('`').enumerate() {
            if i % 2 == 1 && span.starts_with('/') && !span.contains(' ') {
                names.insert(span.to_string());
            }
        }
    }
    names
}

/// The `Topic: {Value: ...}` (or plain `Topic: ...`) of every display and tool.
fn rviz_topics(v: &Yaml, out: &mut Vec<String>) {
    match v {
        Yaml::Mapping(m) => {
            for (k, x) in m {
                let topic_key = k.as_str().is_some_and(|k| k.ends_with("Topic"));
                if topic_key {
                    let name = x["Value"].as_str().or_else(|| x.as_str());
                    out.push(name.unwrap_or("<not a string>").to_string());
                } else {
                    rviz_topics(x, out);
                }
            }
        }
        Yaml::Sequence(s) => s.iter().for_each(|x| rviz_topics(x, out)),
        _ => {}
    }
}

fn classes(v: &Yaml) -> Vec<String> {
    v.as_sequence()
        .map(|s| {
            s.iter()
                .filter_map(|d| d["Class"].as_str().map(str::to_string))
                .collect()
        })
        .unwrap_or_default()
}

#[test]
fn the_rviz_config_names_only_contract_topics_and_shows_every_node() {
    let known = interface_names();
    assert!(
        known.contains("/plan") && known.contains("/replan"),
        "{known:?}"
    );
    let rviz: Yaml = serde_yaml_ng::from_str(&repo_file("docs/rviz/folla.rviz")).unwrap();
    let vm = &rviz["Visualization Manager"];
    assert_eq!(vm["Global Options"]["Fixed Frame"].as_str(), Some("map"));
    let mut topics = Vec::new();
    rviz_topics(&rviz, &mut topics);
    for t in &topics {
        assert!(known.contains(t), "{t} is not in docs/interfaces.md");
    }
    // The map, the plan, and every node's ~/markers as the contract lists them.
    let markers: Vec<&String> = known.iter().filter(|t| t.ends_with("/markers")).collect();
    assert_eq!(markers.len(), 4, "{markers:?}");
    for t in markers.into_iter().chain([&"/map".into(), &"/plan".into()]) {
        assert!(topics.contains(t), "{t} not shown");
    }
    // Goals: RViz's own tool on /goal_pose and Nav2's, which drives /navigate_to_pose.
    let tools = classes(&vm["Tools"]);
    assert!(
        tools.iter().any(|c| c == "rviz_default_plugins/SetGoal"),
        "{tools:?}"
    );
    assert!(
        tools.iter().any(|c| c == "nav2_rviz_plugins/GoalTool"),
        "{tools:?}"
    );
    assert!(
        known.contains("/navigate_to_pose"),
        "no navigate_to_pose action in the contract"
    );
    let panels = classes(&rviz["Panels"]);
    assert!(
        panels.iter().any(|c| c.starts_with("nav2_rviz_plugins/")),
        "{panels:?}"
    );
}

/// The topics a Foxglove panel config names: 3D `topics` keys, plot paths (the part before
/// the first `.`), `topicToRender`, the 3D panel's publish topics.
fn foxglove_topics(panel: &Json) -> Vec<String> {
    let mut out = Vec::new();
    if let Some(t) = panel["topics"].as_object() {
        out.extend(t.keys().cloned());
    }
    for p in panel["paths"].as_array().into_iter().flatten() {
        let path = p["value"].as_str().unwrap_or("<not a string>");
        out.push(path.split('.').next().unwrap_or(path).to_string());
    }
    for key in ["topicToRender"] {
        if let Some(t) = panel[key].as_str() {
            out.push(t.to_string());
        }
    }
    if let Some(t) = panel["publish"]["poseTopic"].as_str() {
        out.push(t.to_string());
    }
    out
}

#[test]
fn the_foxglove_layout_names_only_recorded_channels() {
    let recorded: BTreeSet<&str> = CONTRACT_TOPICS.iter().map(|s| s.name).collect();
    let layout: Json = serde_json::from_str(&repo_file("docs/foxglove/folla.json")).unwrap();
    let panels = layout["configById"].as_object().expect("configById");
    let mut all = Vec::new();
    for (id, panel) in panels {
        let topics = foxglove_topics(panel);
        assert!(
            !topics.is_empty() || id.starts_with("RosOut"),
            "{id} names no topic"
        );
        for t in &topics {
            assert!(
                recorded.contains(t.as_str()),
                "{id}: {t} is not a run.mcap channel"
            );
        }
        all.extend(topics);
    }
    let kinds: BTreeSet<&str> = panels
        .keys()
        .map(|id| id.split('!').next().unwrap_or(id))
        .collect();
    for kind in ["3D", "Plot", "DiagnosticSummary"] {
        assert!(kinds.contains(kind), "no {kind} panel: {kinds:?}");
    }
    let paths: Vec<&str> = panels
        .values()
        .flat_map(|p| p["paths"].as_array().into_iter().flatten())
        .filter_map(|p| p["value"].as_str())
        .collect();
    for p in ["/cmd_vel.linear.x", "/cmd_vel.angular.z"] {
        assert!(paths.contains(&p), "{p} not plotted");
    }
    for t in ["/map", "/plan", "/mpc_controller/diagnostics"] {
        assert!(all.iter().any(|x| x == t), "{t} not shown");
    }
    // Every panel of the layout tree is configured, and every configured panel is placed.
    let mut placed = Vec::new();
    fn leaves<'a>(node: &'a Json, out: &mut Vec<&'a str>) {
        match node {
            Json::String(s) => out.push(s),
            Json::Object(o) => {
                for k in ["first", "second"] {
                    if let Some(n) = o.get(k) {
                        leaves(n, out);
                    }
                }
            }
            _ => {}
        }
    }
    leaves(&layout["layout"], &mut placed);
    let mut ids: Vec<&str> = panels.keys().map(String::as_str).collect();
    placed.sort_unstable();
    ids.sort_unstable();
    assert_eq!(placed, ids);
}
