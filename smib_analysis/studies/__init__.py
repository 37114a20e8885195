"""Studies built on the model, the controllers and the analyses (each returns a results object)."""
