# Ground truth of every simulated bot, at the simulation time of the header.
Header header
SimBotTruth[] bots
