//! The per-episode options of a [`TaskEnv`]: set for the resets to come, applied at each
//! reset ([`TaskEnv::reset`] switches the episode's parameters to them).

use serde_json::Value;

use super::{TaskEnv, TaskError};
use crate::error::ParamError;
use crate::task::options::episode_config;
use crate::task::params::TaskParams;

impl TaskEnv {
    /// The parameters of the episode in progress: the constructor's with the per-episode
    /// options of its reset ([`TaskEnv::set_episode_options`]).
    pub fn episode_params(&self) -> &TaskParams {
        &self.episode_params
    }

    /// The per-episode options in effect for the next resets (a JSON object; empty: none).
    pub fn episode_options(&self) -> &Value {
        &self.episode_options
    }

    /// Sets the per-episode options of the following resets (until set again): a JSON object
    /// with the keys of [`super::EPISODE_OPTION_KEYS`] (`wind`, `sensors`, `params`), applied
    /// to the constructor's parameters and validated as the constructor's options are
    /// ([`episode_config`]: errors name the field); `{}` or `null` returns to the
    /// constructor's. The episode in progress is not changed. On error nothing changes.
    pub fn set_episode_options(&mut self, options_json: &str) -> Result<(), TaskError> {
        let value: Value = serde_json::from_str(options_json).map_err(|e| {
            ParamError::new(
                "options",
                format!("{options_json:?} ({e})"),
                "a JSON object",
            )
        })?;
        self.set_episode_options_value(value)
    }

    pub(super) fn set_episode_options_value(&mut self, value: Value) -> Result<(), TaskError> {
        let value = match value {
            Value::Null => Value::Object(Default::default()),
            v => v,
        };
        if value == self.episode_options {
            return Ok(());
        }
        let params = match &value {
            Value::Object(m) if m.is_empty() => self.params.clone(),
            v => episode_config(&self.params, &v.to_string())?,
        };
        self.next_params = params;
        self.episode_options = value;
        Ok(())
    }
}
