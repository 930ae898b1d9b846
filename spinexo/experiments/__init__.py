"""The paper's section V as runnable scenarios: diagrams, metrics, figures and the report."""
