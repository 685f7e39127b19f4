tiles:
- [straight/E, straight/E]
