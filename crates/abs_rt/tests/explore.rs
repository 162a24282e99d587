mod common;
use common::*;
use rig_sim::Scenario;

#[test]
#[ignore]
fn explore() {
    for (name, duty) in ROADS {
        let sc = Scenario::builtin(name).unwrap();
        let p = params_from_plant(&sc.plant);
        let f = run(&sc, duty, p);
        println!("{name}: {f:?}");
    }
}
