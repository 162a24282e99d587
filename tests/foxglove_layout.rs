//! The checked-in Foxglove layout (`foxglove/absrig-layout.json`) plots only what the logs
//! hold: every plotted message path is `/<channel>.<field>` of a channel of
//! `rig_loop::fields` (topic `/` + `Group::name()`, fields of that group plus `tick` and
//! `time_s`), and the log panel reads the events topic.

use rig_loop::fields::{FIELDS, Group};

fn layout() -> serde_json::Value {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/foxglove/absrig-layout.json");
    serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap()
}

fn field_exists(topic: &str, field: &str) -> bool {
    let Some(group) = Group::ALL
        .iter()
        .find(|g| format!("/{}", g.name()) == topic)
    else {
        return false;
    };
    ["tick", "time_s"].contains(&field)
        || FIELDS.iter().any(|f| f.group == *group && f.name == field)
}

/// Every panel id the mosaic tree names.
fn panels_in_tree(node: &serde_json::Value, out: &mut Vec<String>) {
    match node {
        serde_json::Value::String(id) => out.push(id.clone()),
        serde_json::Value::Object(split) => {
            for side in ["first", "second"] {
                panels_in_tree(&split[side], out);
            }
        }
        other => panic!("not a mosaic node: {other}"),
    }
}

#[test]
fn every_plotted_path_exists_in_the_logs() {
    let layout = layout();
    let configs = layout["configById"].as_object().unwrap();
    let mut plotted = 0;
    for (id, config) in configs {
        if id.starts_with("Plot!") {
            for path in config["paths"].as_array().unwrap() {
                let value = path["value"].as_str().unwrap();
                let (topic, field) = value.split_once('.').unwrap();
                assert!(
                    field_exists(topic, field),
                    "{id}: {value} is not in the logs"
                );
                plotted += 1;
            }
        } else if id.starts_with("RosOut!") {
            assert_eq!(config["topicToRender"], "/events", "{id}");
        } else {
            panic!("unexpected panel {id}");
        }
    }
    assert!(plotted >= 12);
    // the tree shows every configured panel, once
    let mut shown = Vec::new();
    panels_in_tree(&layout["layout"], &mut shown);
    shown.sort();
    let mut configured: Vec<String> = configs.keys().cloned().collect();
    configured.sort();
    assert_eq!(shown, configured);
}

#[test]
fn a_path_that_is_not_logged_is_caught() {
    assert!(field_exists("/rig/truth", "slip"));
    assert!(field_exists("/abs/control", "duty"));
    assert!(!field_exists("/abs/control", "slip"));
    assert!(!field_exists("/rig/nothing", "slip"));
}
