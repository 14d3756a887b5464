"""The paper's experiment (Sec. V): random scene sets, the benchmark runner and its report."""
