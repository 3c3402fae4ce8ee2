//! Python bindings of tetherfly. Filled in by the Python-package work; the core is in `env-core`.
