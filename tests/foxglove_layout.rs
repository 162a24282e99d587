//! The checked-in Foxglove layout (`foxglove/absrig-layout.json`) plots only what the logs
//! hold: every plotted message path is `/<topic>.<property>` of a channel the MCAP log
//! writes, checked against that channel's JSON schema (`rig_log::channels`), and the log
//! panel reads the events topic.

fn layout() -> serde_json::Value {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/foxglove/absrig-layout.json");
    serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap()
}

/// The channel on `topic` has a number (or integer, boolean) property `field` in its schema.
fn field_exists(topic: &str, field: &str) -> bool {
    rig_log::channels::channels().iter().any(|c| {
        c.topic == topic
            && c.schema["properties"].get(field).is_some_and(|p| {
                ["number", "integer", "boolean"].contains(&p["type"].as_str().unwrap_or(""))
            })
    })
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
            assert_eq!(
                config["topicToRender"],
                rig_log::channels::EVENTS_TOPIC,
                "{id}"
            );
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
