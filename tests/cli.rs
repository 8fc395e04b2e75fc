//! The one integration-test binary: every test runs the real `crazy-tools`
//! from a scratch folder under `target/test-scratch/`.

mod util;

mod argfuzz;
mod conventions;
mod disk;
mod dither;
mod edges;
mod guard;
mod hard_cases;
mod help;
mod layers;
mod make;
mod mapmake;
mod maprule;
mod names;
mod newcomer;
mod pairs;
mod preview;
mod readme;
mod report;
mod robustness;
mod site;
mod startup;
mod tables;
mod walk;
