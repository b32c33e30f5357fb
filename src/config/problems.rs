//! A list of broken rules as the rules collect them, with the checks that
//! recur (finite, positive, a mode count).

use crate::config::ConfigError;
use std::fmt;

#[derive(Default)]
pub(crate) struct Problems(pub(crate) Vec<ConfigError>);

impl Problems {
    pub(crate) fn push(&mut self, path: &str, value: impl fmt::Display, rule: String) {
        self.0.push(ConfigError {
            path: path.to_string(),
            value: value.to_string(),
            rule,
        });
    }
    pub(crate) fn finite(&mut self, path: &str, v: f64) {
        if !v.is_finite() {
            self.push(path, v, "must be a finite number".into());
        }
    }
    pub(crate) fn positive(&mut self, path: &str, v: f64) {
        if !(v.is_finite() && v > 0.0) {
            self.push(path, v, "must be a finite number > 0".into());
        }
    }
    pub(crate) fn non_negative(&mut self, path: &str, v: f64) {
        if !(v.is_finite() && v >= 0.0) {
            self.push(path, v, "must be a finite number ≥ 0".into());
        }
    }
    pub(crate) fn modes(&mut self, path: &str, n: usize, least: usize) {
        if !(least..=200).contains(&n) {
            let why = if least == 2 {
                "heave and pitch: 2 is a rigid aircraft"
            } else {
                "heave, pitch and at least one elastic mode"
            };
            self.push(path, n, format!("must be between {least} and 200 ({why})"));
        }
    }
}
