# Every bot the rescue centre knows, published latched on /rescue/status.
Header header
BotStatus[] bots
