"""What every benchmark does with its figures: print them and write them as markdown under
reports/ (git-ignored)."""
import os


def write_report(path, lines):
    """Print the report's lines and write them to `path` (its folder is created)."""
    text = "\n".join(lines) + "\n"
    print(text)
    os.makedirs(os.path.dirname(path), exist_ok=True)
    with open(path, "w") as stream:
        stream.write(text)
    print("written to %s" % path)
