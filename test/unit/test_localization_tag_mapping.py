"""Tag -> bot: the Duckietown convention by default, the 2019 file format or YAML on demand."""
import os

import pytest

from city_rescue.localization.tag_mapping import TagMapping, TagMappingError, load_tag_mapping, parse_tag_mapping


def test_default_is_tag_399_plus_n():
    mapping = TagMapping()
    assert mapping.bot_for(425) == 26 and mapping.bot_for(400) == 1 and mapping.bot_for(439) == 40
    assert mapping.bot_for(399) is None and mapping.bot_for(308) is None


def test_2019_text_format_with_comments():
    text = "# bots of the lab\ntag:bot\n425:26\n 426 : 27 \n\n430:5  # spare\n"
    assert parse_tag_mapping(text) == {425: 26, 426: 27, 430: 5}


def test_yaml_formats():
    assert parse_tag_mapping("425: 26\n426: 27\n") == {425: 26, 426: 27}
    assert parse_tag_mapping("tags:\n  7: 3\n") == {7: 3}


def test_file_replaces_the_convention(tmp_path):
    path = tmp_path / "bot_tag_mapping"
    path.write_text("425:26\n")
    mapping = load_tag_mapping(str(path))
    assert mapping.bot_for(425) == 26 and mapping.bot_for(426) is None
    assert load_tag_mapping("").bot_for(426) == 27


@pytest.mark.parametrize("text", ["425:26\n425:27\n", "tags: [1, 2]\n", "425: abc\n", "7: 0\n",
                                  "{unclosed\n"])
def test_bad_mapping_is_refused(text):
    with pytest.raises(TagMappingError, match="m.txt: "):
        parse_tag_mapping(text, "m.txt")


def test_missing_mapping_file_is_refused(tmp_path):
    with pytest.raises(TagMappingError, match="cannot read"):
        load_tag_mapping(str(tmp_path / "nope"))


def test_shipped_mapping_file_spells_out_the_convention():
    path = os.path.join(os.path.dirname(__file__), "..", "..", "config", "tag_mapping.yaml")
    mapping, default = load_tag_mapping(path), TagMapping()
    assert len(mapping) == 40
    assert all(mapping.bot_for(tag) == default.bot_for(tag) for tag in range(300, 500))
