//! The scorecard over any set of named controllers: a user's law is scored and ranked next
//! to the built-ins where the scorecard ranks (`wet`), and not ranked where the target slip
//! is out of reach (`dry`).

use abs_rt::controller::{ControllerKind, LawContext, LawOutput, LawPolicy, SlipLaw};
use rig_loop::{Contender, LawFactory};
use rig_sim::Scenario;
use studies::compare::{self, CompareError};

/// A trivial law: a constant fraction of the brake's largest torque on every braking tick.
#[derive(Debug, Clone)]
struct ConstantTorque {
    fraction: f64,
    supervised: bool,
}

impl SlipLaw for ConstantTorque {
    fn name(&self) -> &str {
        "constant-torque"
    }

    fn policy(&self) -> LawPolicy {
        LawPolicy {
            supervised: self.supervised,
            ..LawPolicy::SUPERVISED
        }
    }

    fn reset(&mut self) {}

    fn command(&mut self, ctx: &LawContext<'_>) -> LawOutput {
        LawOutput::torque(self.fraction * ctx.max_torque_nm())
    }
}

fn law(name: &str, supervised: bool) -> Contender {
    Contender::Law(LawFactory::new(name, move || ConstantTorque {
        fraction: 0.3,
        supervised,
    }))
}

fn scenarios() -> Vec<Scenario> {
    ["wet", "dry"]
        .iter()
        .map(|n| Scenario::builtin(n).unwrap())
        .collect()
}

#[test]
fn a_user_law_is_ranked_on_wet_and_not_on_dry() {
    let contenders = [
        Contender::Builtin(ControllerKind::GainScheduled),
        Contender::Builtin(ControllerKind::Oracle),
        Contender::Builtin(ControllerKind::None),
        law("constant", true),
        law("constant-unsupervised", false),
    ];
    let card = compare::run(&scenarios(), &contenders).unwrap();
    let wet = &card.scenarios[0];
    let dry = &card.scenarios[1];
    assert_eq!(
        (wet.scenario.as_str(), dry.scenario.as_str()),
        ("wet", "dry")
    );
    for s in [wet, dry] {
        let names: Vec<&str> = s
            .runs
            .iter()
            .map(|r| r.summary.controller.as_str())
            .collect();
        assert_eq!(
            names,
            ["gs", "oracle", "none", "constant", "constant-unsupervised"]
        );
        let ranked: Vec<&str> = s.ranking.iter().map(|r| r.controller.as_str()).collect();
        assert_eq!(ranked, names);
    }
    // wet: the target slip is reachable, gs and the user law are ranked by slip RMSE; not
    // oracle (true friction), not none and not the law declared unsupervised
    assert!(wet.reachability.reachable);
    let (gs, constant) = (wet.rank_of("gs"), wet.rank_of("constant"));
    assert!(gs.is_some() && constant.is_some(), "{:?}", wet.ranking);
    for name in ["oracle", "none", "constant-unsupervised"] {
        assert_eq!(wet.rank_of(name), None, "{name}");
    }
    let rmse = |name: &str| {
        wet.runs
            .iter()
            .find(|r| r.summary.controller == name)
            .unwrap()
            .summary
            .slip_rmse
    };
    assert_eq!(
        gs < constant,
        rmse("gs") < rmse("constant"),
        "{:?}: {} vs {}",
        wet.ranking,
        rmse("gs"),
        rmse("constant")
    );
    assert_eq!(gs.min(constant), Some(1));
    // dry: unreachable, nobody is ranked
    assert!(!dry.reachability.reachable);
    assert!(
        dry.ranking.iter().all(|r| r.rank.is_none()),
        "{:?}",
        dry.ranking
    );
    // the JSON: one {controller, rank} per run, rank null where not ranked
    let json = serde_json::to_value(&card).unwrap();
    let entries = json["scenarios"][0]["ranking"].as_array().unwrap();
    assert_eq!(entries.len(), 5);
    assert_eq!(entries[3]["controller"], "constant");
    assert!(entries[3]["rank"].is_u64() && entries[2]["rank"].is_null());
    assert!(json["scenarios"][1]["ranking"][0]["rank"].is_null());
    assert_eq!(json["schema_minor"], 3);
    // the checks that need built-ins not among the contenders are left out
    assert!(
        card.checks
            .iter()
            .all(|c| !c.name.contains("smallest slip_rmse") && !c.name.contains("full brake")),
        "{:?}",
        card.checks
    );
    assert!(
        card.checks
            .iter()
            .any(|c| c.name == "wet: no wheel lock with gs")
    );
    assert!(
        card.checks
            .iter()
            .any(|c| c.name == "dry: gs stop distance within 1% of oracle")
    );
}

#[test]
fn contender_names_are_unique() {
    let e = compare::run(&scenarios()[..1], &[law("x", true), law("x", true)]).unwrap_err();
    assert_eq!(e, CompareError::DuplicateName("x".into()));
    assert!(e.to_string().contains("\"x\" is given twice"), "{e}");
    assert_eq!(
        compare::run(&scenarios()[..1], &[]).unwrap_err(),
        CompareError::NoContender
    );
}
