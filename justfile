# The same commands README.md gives, as recipes.

# Run the paper's study and write reports/tase2018/.
run:
    cargo run --release --locked -- run experiments/tase2018.toml

# Run every test (what CI runs).
test:
    cargo test --locked

# Validate an experiment file and its dataset.
check experiment="experiments/tase2018.toml":
    cargo run --locked -- check {{experiment}}

# Benchmarks (release build), medians per kernel.
bench:
    cargo bench --locked
