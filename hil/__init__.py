"""Hardware-in-the-loop harness: float64 references, plant simulator, oracles, virtual CAN."""
