"""The paper's experiments, the baselines and the caging benchmark: users of Procedure 1,
each with its report."""
