"""The paper's experiments beyond Table II, each one command (``semsafe experiments NAME``).

Every experiment module has ``run(episodes, seed, out) -> dict`` (its table as a JSON-ready
document, its figure written into the folder ``out``) and ``markdown(doc) -> str`` (the table
for the report, ``report.py``).
"""
