//! Flags that several commands share (one struct each, flattened into the commands'
//! own), and the value parsers of typed flags: clap turns `--shard`, `--engine` and
//! `--law` into values before any command runs, and a bad value is refused with its
//! own one-line message.

use clap::builder::{PossibleValue, TypedValueParser};
use granular_api::Error;
use granular_api::study::StudySource;
use granular_ensemble::rundir::Shard;
use std::ffi::OsStr;
use std::path::PathBuf;

/// The study a command runs: a configuration file, or an embedded preset.
#[derive(Debug, clap::Args)]
pub struct StudyArgs {
    /// Study configuration (TOML); default: the `quick` preset.
    pub config: Option<PathBuf>,
    /// Use an embedded preset instead of a file (see `granular presets`).
    #[arg(long, value_name = "NAME")]
    pub preset: Option<String>,
}

impl StudyArgs {
    /// The study named, if any (a file and a preset together are refused).
    pub fn source(&self) -> Result<Option<StudySource>, Error> {
        StudySource::choose(self.config.clone(), self.preset.clone())
    }
}

/// Worker threads.
#[derive(Debug, clap::Args)]
pub struct ThreadsArgs {
    /// Worker threads; default: all available cores.
    #[arg(long, value_name = "N")]
    pub threads: Option<usize>,
}

/// A flag value refused by its parser; the message names the flag and is printed as it
/// is (see [`crate::cli::main`]).
#[derive(Debug)]
pub struct FlagError(pub String);

impl std::fmt::Display for FlagError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.0)
    }
}

impl std::error::Error for FlagError {}

/// `--shard I/N`.
pub fn shard(s: &str) -> Result<Shard, FlagError> {
    granular_api::run::parse_shard(s).map_err(FlagError)
}

/// A value named by one of a fixed list of names (`--engine`, `--law`): parsed by the
/// type's `FromStr`, listed in the help from the type's list, so a new name needs no
/// edit here.
#[derive(Clone)]
pub struct Named<T: 'static> {
    all: &'static [T],
    name: fn(T) -> &'static str,
}

/// A type whose values have names.
pub trait Names: Copy + Send + Sync + std::str::FromStr<Err = String> + 'static {
    /// Every value, in the order the help lists them.
    fn all() -> &'static [Self];
    /// A value's name.
    fn name(self) -> &'static str;
}

impl Names for granular_core::engine::EngineKind {
    fn all() -> &'static [Self] {
        Self::ALL
    }
    fn name(self) -> &'static str {
        self.name()
    }
}

impl Names for granular_core::restitution::LawKind {
    fn all() -> &'static [Self] {
        Self::ALL
    }
    fn name(self) -> &'static str {
        self.name()
    }
}

/// The value parser of a [`Names`] type.
pub fn named<T: Names>() -> Named<T> {
    Named {
        all: T::all(),
        name: T::name,
    }
}

impl<T: Names> TypedValueParser for Named<T> {
    type Value = T;

    fn parse_ref(
        &self,
        cmd: &clap::Command,
        arg: Option<&clap::Arg>,
        value: &OsStr,
    ) -> Result<T, clap::Error> {
        let flag = arg
            .and_then(clap::Arg::get_long)
            .map_or_else(String::new, |l| format!("--{l}: "));
        let parse = move |s: &str| s.parse::<T>().map_err(|e| FlagError(format!("{flag}{e}")));
        parse.parse_ref(cmd, arg, value)
    }

    fn possible_values(&self) -> Option<Box<dyn Iterator<Item = PossibleValue> + '_>> {
        Some(Box::new(
            self.all.iter().map(|&v| PossibleValue::new((self.name)(v))),
        ))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use clap::Parser;
    use granular_core::engine::EngineKind;

    #[derive(Debug, Parser)]
    struct Probe {
        #[arg(long, value_parser = named::<EngineKind>())]
        engine: Option<EngineKind>,
        #[arg(long, value_parser = shard)]
        shard: Option<Shard>,
    }

    fn refusal(args: &[&str]) -> String {
        let e = Probe::try_parse_from(args).unwrap_err();
        std::error::Error::source(&e)
            .and_then(|s| s.downcast_ref::<FlagError>())
            .map(|f| f.0.clone())
            .unwrap_or_else(|| format!("not a FlagError: {e}"))
    }

    #[test]
    fn typed_flags_parse_and_refuse_with_their_own_message() {
        let p = Probe::try_parse_from(["p", "--engine", "ghost", "--shard", "2/5"]).unwrap();
        assert_eq!(p.engine, Some(EngineKind::Ghost));
        assert_eq!(p.shard, Some(Shard { index: 2, count: 5 }));
        assert_eq!(
            refusal(&["p", "--engine", "warp"]),
            format!(
                "--engine: unknown engine 'warp' (expected {})",
                EngineKind::names()
            )
        );
        assert_eq!(
            refusal(&["p", "--engine", "runs"]),
            "--engine: the runs engine was retired: use ghost (the same pass-through picture, \
             faster) or hybrid (the default)"
        );
        assert_eq!(
            refusal(&["p", "--shard", "3/3"]),
            "--shard 3/3: the index must be below the count (shards are 0-based: 0/3 .. 2/3)"
        );
    }
}
