//! Planner options by name (FORMATS.md "Commands": the Python package's `**options`): the
//! command line's flags of `plan` and `next`, `-` written `_` (`--grasp-only` is
//! `grasp_only`), with the same defaults and the same limits. Every error names the option.

use crate::error::JsonError;
use crate::read_value::kind;
use pushgrasp_core::{Branching, PlanOptions, PushSearch, RateBy};
use serde_json::{Map, Value};

/// Which command the options are for: `plan` also takes `max_actions` and `no_timings`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum OptionsFor {
    Plan,
    Next,
}

/// The options of `next` (and of a session).
pub const NEXT_OPTIONS: [&str; 15] = [
    "horizon",
    "grasp_only",
    "low_level_only",
    "push_search",
    "branching",
    "rate_by",
    "time_budget",
    "serial",
    "runners_up",
    "refill_runners_up",
    "reach_margin",
    "per_misplaced",
    "motion_rerank",
    "directions",
    "seed",
];

/// Every `RateBy`, in the order its names are listed.
const RATE_BYS: [RateBy; 2] = [RateBy::Transit, RateBy::Time];

/// `rate_by`'s name, in the options and in a plan's `rating`.
pub(crate) fn rate_by_name(rate_by: RateBy) -> &'static str {
    match rate_by {
        RateBy::Transit => "transit",
        RateBy::Time => "time",
    }
}

/// The `RateBy` named `name`.
pub(crate) fn rate_by_named(name: &str) -> Option<RateBy> {
    RATE_BYS.into_iter().find(|&r| rate_by_name(r) == name)
}

/// The options `plan` takes besides [`NEXT_OPTIONS`].
pub const PLAN_ONLY_OPTIONS: [&str; 2] = ["max_actions", "no_timings"];

/// Planner options from `{name: value}`; absent names keep the command line's defaults
/// (`rate_by`, `per_misplaced` and `refill_runners_up` unset: chosen for the scene,
/// `PlanOptions::for_scene`).
/// Unknown names, wrong types, values out of range and `low_level_only` with an option
/// it excludes (`horizon`, `branching`, `time_budget`, `rate_by`, `per_misplaced`,
/// `motion_rerank`) are errors naming the option.
pub fn options_from_value(given: &Map<String, Value>, command: OptionsFor) -> Result<PlanOptions, JsonError> {
    for name in given.keys() {
        let known = NEXT_OPTIONS.contains(&name.as_str())
            || (command == OptionsFor::Plan && PLAN_ONLY_OPTIONS.contains(&name.as_str()));
        if !known {
            let also = if PLAN_ONLY_OPTIONS.contains(&name.as_str()) { " (an option of plan only)" } else { "" };
            let mut names: Vec<&str> = NEXT_OPTIONS.to_vec();
            if command == OptionsFor::Plan {
                names.extend(PLAN_ONLY_OPTIONS);
            }
            return Err(JsonError::invalid(
                name.as_str(),
                format!("unknown option{also}; the options are {}", names.join(", ")),
            ));
        }
    }
    let get = |name: &str| given.get(name).filter(|v| !v.is_null());
    let mut o = PlanOptions::default();
    if let Some(v) = get("horizon") {
        o.horizon = integer("horizon", v, 1)?;
    }
    if let Some(v) = get("grasp_only") {
        o.grasp_only = boolean("grasp_only", v)?;
    }
    if let Some(v) = get("low_level_only") {
        o.low_level_only = boolean("low_level_only", v)?;
        if o.low_level_only {
            if let Some(other) = ["horizon", "branching", "time_budget", "rate_by", "per_misplaced", "motion_rerank"]
                .into_iter()
                .find(|n| get(n).is_some())
            {
                return Err(JsonError::invalid(
                    "low_level_only",
                    format!("cannot be used with {other} (there is no high level to configure)"),
                ));
            }
        }
    }
    if let Some(v) = get("push_search") {
        o.push.search = match choice("push_search", v, &["exact", "dense"])? {
            "exact" => PushSearch::Exact,
            _ => PushSearch::Dense,
        };
    }
    if let Some(v) = get("branching") {
        o.branching = match choice("branching", v, &["all", "best-per-region", "paper"])? {
            "all" => Branching::All,
            "best-per-region" => Branching::BestPerRegion,
            _ => Branching::Paper,
        };
    }
    if let Some(v) = get("rate_by") {
        o.rate_by = rate_by_named(choice("rate_by", v, &RATE_BYS.map(rate_by_name))?);
    }
    if let Some(v) = get("time_budget") {
        o.time_budget = Some(non_negative("time_budget", v)?);
    }
    if let Some(v) = get("serial") {
        let serial = boolean("serial", v)?;
        o.parallel = !serial;
        o.push.parallel = !serial;
    }
    if let Some(v) = get("runners_up") {
        o.runners_up = integer("runners_up", v, 0)?;
    }
    if let Some(v) = get("refill_runners_up") {
        o.refill_runners_up = Some(boolean("refill_runners_up", v)?);
    }
    if let Some(v) = get("reach_margin") {
        o.reach_margin = non_negative("reach_margin", v)?;
    }
    if let Some(v) = get("per_misplaced") {
        o.per_misplaced = Some(non_negative("per_misplaced", v)?);
    }
    if let Some(v) = get("motion_rerank") {
        o.motion_rerank = integer("motion_rerank", v, 0)?;
    }
    if let Some(v) = get("directions") {
        o.push.directions = integer("directions", v, 1)?;
    }
    // Accepted for the contract (`--seed`), checked, but it seeds nothing: the planner
    // makes no random choice.
    if let Some(v) = get("seed") {
        integer::<u64>("seed", v, 0)?;
    }
    if let Some(v) = get("max_actions") {
        o.max_actions = integer("max_actions", v, 0)?;
    }
    if let Some(v) = get("no_timings") {
        o.record_time = !boolean("no_timings", v)?;
    }
    Ok(o)
}

fn boolean(name: &str, v: &Value) -> Result<bool, JsonError> {
    v.as_bool().ok_or_else(|| JsonError::invalid(name, format!("expected true or false, found {}", kind(v))))
}

/// A whole number at least `min` (`3.0` counts as 3, as in scenes).
fn integer<T: TryFrom<u64>>(name: &str, v: &Value, min: u64) -> Result<T, JsonError> {
    let n =
        v.as_u64().or_else(|| v.as_f64().filter(|f| f.fract() == 0.0 && (0.0..9.0e15).contains(f)).map(|f| f as u64));
    let bad = || JsonError::invalid(name, format!("expected a whole number at least {min}, found {}", kind(v)));
    match n {
        Some(n) if n >= min => T::try_from(n).map_err(|_| bad()),
        _ => Err(bad()),
    }
}

fn non_negative(name: &str, v: &Value) -> Result<f64, JsonError> {
    match v.as_f64() {
        Some(x) if x.is_finite() && x >= 0.0 => Ok(x),
        _ => Err(JsonError::invalid(name, format!("expected a finite number at least 0, found {}", kind(v)))),
    }
}

fn choice<'a>(name: &str, v: &Value, names: &[&'a str]) -> Result<&'a str, JsonError> {
    let s = v.as_str().map(|s| s.replace('_', "-"));
    names.iter().copied().find(|n| s.as_deref() == Some(*n)).ok_or_else(|| {
        let quoted: Vec<String> = names.iter().map(|n| format!("{n:?}")).collect();
        JsonError::invalid(name, format!("expected one of {}, found {}", quoted.join(", "), kind(v)))
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use serde_json::json;

    fn opts(v: Value, c: OptionsFor) -> Result<PlanOptions, JsonError> {
        options_from_value(v.as_object().unwrap(), c)
    }

    fn field(v: Value, c: OptionsFor) -> String {
        opts(v, c).unwrap_err().field().unwrap().to_string()
    }

    #[test]
    fn options_by_name_set_what_the_flags_set() {
        let o = opts(
            json!({"horizon": 3, "branching": "best_per_region", "serial": true, "runners_up": 0,
                   "reach_margin": 0.01, "directions": 8, "seed": 7, "time_budget": 2.5, "push_search": "dense"}),
            OptionsFor::Next,
        )
        .unwrap();
        assert_eq!((o.horizon, o.branching, o.parallel, o.push.parallel), (3, Branching::BestPerRegion, false, false));
        assert_eq!((o.runners_up, o.reach_margin, o.push.directions), (0, 0.01, 8));
        assert_eq!((o.time_budget, o.push.search), (Some(2.5), PushSearch::Dense));
        assert_eq!(o.rate_by, None, "the default: the scene's");
        assert_eq!(opts(json!({"rate_by": "time"}), OptionsFor::Next).unwrap().rate_by, Some(RateBy::Time));
        assert_eq!(opts(json!({"rate_by": "transit"}), OptionsFor::Next).unwrap().rate_by, Some(RateBy::Transit));
        assert_eq!(o.per_misplaced, None, "the default: the scene's");
        assert_eq!(opts(json!({"per_misplaced": 0.05}), OptionsFor::Next).unwrap().per_misplaced, Some(0.05));
        assert_eq!(
            (o.motion_rerank, opts(json!({"motion_rerank": 8}), OptionsFor::Next).unwrap().motion_rerank),
            (0, 8)
        );
        assert_eq!(o.refill_runners_up, None, "the default: the scene's");
        assert_eq!(opts(json!({"refill_runners_up": true}), OptionsFor::Next).unwrap().refill_runners_up, Some(true));
        assert_eq!(opts(json!({"refill_runners_up": false}), OptionsFor::Next).unwrap().refill_runners_up, Some(false));
        let o = opts(json!({"max_actions": 5, "no_timings": true, "grasp_only": true}), OptionsFor::Plan).unwrap();
        assert_eq!((o.max_actions, o.record_time, o.grasp_only), (5, false, true));
        let d = opts(json!({"time_budget": null}), OptionsFor::Next).unwrap();
        assert_eq!(format!("{d:?}"), format!("{:?}", PlanOptions::default()));
    }

    #[test]
    fn bad_options_are_named() {
        assert_eq!(field(json!({"horizn": 3}), OptionsFor::Next), "horizn");
        assert_eq!(field(json!({"per_misplaced": -0.1}), OptionsFor::Next), "per_misplaced");
        assert_eq!(field(json!({"motion_rerank": 1.5}), OptionsFor::Next), "motion_rerank");
        assert_eq!(field(json!({"low_level_only": true, "per_misplaced": 0.1}), OptionsFor::Next), "low_level_only");
        assert_eq!(field(json!({"max_actions": 3}), OptionsFor::Next), "max_actions");
        assert_eq!(field(json!({"horizon": 0}), OptionsFor::Next), "horizon");
        assert_eq!(field(json!({"horizon": 2.5}), OptionsFor::Next), "horizon");
        assert_eq!(field(json!({"horizon": "3"}), OptionsFor::Next), "horizon");
        assert_eq!(field(json!({"horizon": true}), OptionsFor::Next), "horizon");
        assert_eq!(field(json!({"seed": -1}), OptionsFor::Next), "seed");
        assert_eq!(field(json!({"grasp_only": 1}), OptionsFor::Next), "grasp_only");
        assert_eq!(field(json!({"refill_runners_up": "yes"}), OptionsFor::Next), "refill_runners_up");
        assert_eq!(field(json!({"reach_margin": -0.1}), OptionsFor::Next), "reach_margin");
        assert_eq!(field(json!({"time_budget": "soon"}), OptionsFor::Next), "time_budget");
        assert_eq!(field(json!({"branching": "some"}), OptionsFor::Next), "branching");
        assert_eq!(field(json!({"rate_by": "seconds"}), OptionsFor::Next), "rate_by");
        assert_eq!(field(json!({"rate_by": 1}), OptionsFor::Next), "rate_by");
        assert_eq!(field(json!({"low_level_only": true, "rate_by": "time"}), OptionsFor::Next), "low_level_only");
        assert_eq!(field(json!({"low_level_only": true, "horizon": 2}), OptionsFor::Next), "low_level_only");
        assert!(opts(json!({"low_level_only": true, "seed": 2}), OptionsFor::Next).is_ok());
    }
}
