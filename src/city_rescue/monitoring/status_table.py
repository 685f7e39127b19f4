"""Text table of the rescue centre's bot records (scripts/rescue_status).

Works on any objects with BotStatus's fields, so it needs no ROS import; times are
seconds (float) or objects with to_sec(), zero meaning "never".
"""

COLUMNS = ("BOT", "MON", "FSM STATE", "X", "Y", "HEAD", "ROAD", "DISTRESS", "RESCUE", "FOR",
           "STILL", "SEEN")


def _seconds(value):
    return value.to_sec() if hasattr(value, "to_sec") else float(value)


def _age(now, when):
    when = _seconds(when)
    return "-" if when <= 0.0 else "%.0fs" % max(0.0, now - when)


def rows(bots, now):
    """One list of cell strings per bot."""
    table = []
    for bot in bots:
        cells = ["%.2f" % bot.x, "%.2f" % bot.y, "%.0f" % bot.heading_deg] if bot.pose_valid \
            else ["-", "-", "-"]
        table.append([
            bot.veh, "yes" if bot.monitored else "no", bot.fsm_state or "-", *cells,
            ("yes" if bot.on_road else "no") if bot.pose_valid else "-",
            bot.distress_name, "yes" if bot.in_rescue else "no",
            _age(now, bot.rescue_since) if bot.in_rescue else "-",
            _age(now, bot.last_moved) if bot.pose_valid else "-",
            _age(now, getattr(bot, "last_seen", 0.0)),
        ])
    return table


def format_table(bots, now):
    """Aligned table with a header line; 'no bots known' when empty."""
    body = rows(bots, now)
    if not body:
        return "no bots known to the rescue centre"
    widths = [max(len(c) for c in column) for column in zip(COLUMNS, *body)]
    lines = ["  ".join(cell.ljust(w) for cell, w in zip(line, widths)).rstrip()
             for line in [list(COLUMNS)] + body]
    return "\n".join(lines)
