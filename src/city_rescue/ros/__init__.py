"""What every node and tool shares: private masters, processes, waiting, conversions, parameters."""
