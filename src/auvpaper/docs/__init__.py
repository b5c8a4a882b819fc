"""The docs as pipeline outputs: each generated block of README.md and docs/ a function of a
run (``blocks``), and the pages they are written into with the figures they show (``pages``)."""
