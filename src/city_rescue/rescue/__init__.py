"""Lab server: distress classification, the centre's bookkeeping, agent supervision, agent logic, controllers."""
