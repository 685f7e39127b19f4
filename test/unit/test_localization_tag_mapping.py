"""Tag -> bot: the Duckietown convention by default, the 2019 file format or YAML on demand."""
import os

import pytest

from city_rescue.localization.bot_pose import MOUNTS, TagMount
from city_rescue.localization.tag_mapping import (
    TagMapping, TagMappingError, Vehicle, load_tag_mapping, parse_tag_database, parse_tag_mapping)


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


@pytest.mark.parametrize("text", ["425:26\n425:27\n", "tags: [1, 2]\n", "425: a-b\n", "7: 0\n",
                                  "401: x\n402: x\n", "401: 2\n402: autobot02\n",
                                  "- {tag_id: 401, tag_type: Localization}\n",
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


def test_vehicle_names_and_numbers():
    mapping = TagMapping(parse_tag_database("401: bwstod\n425: 26\n430: autobot12\n50: duckie\n"))
    assert mapping.vehicle_for(401) == Vehicle("bwstod", 2)      # the tag's autobot slot
    assert mapping.vehicle_for(425) == Vehicle("autobot26", 26)
    assert mapping.vehicle_for(430) == Vehicle("autobot12", 12)  # the name's number wins
    assert mapping.vehicle_for(50) == Vehicle("duckie", 50)
    assert mapping.name_for_number(2) == "bwstod" and mapping.number_for_name("bwstod") == 2
    assert mapping.vehicle_for(402) is None and mapping.number_for_name("nobody") is None


def test_duckietown_tag_database_layout():
    text = ("- {tag_id: 58, tag_type: TrafficSign, traffic_sign_type: stop, vehicle_name: null}\n"
            "- {tag_id: 401, tag_type: Vehicle, vehicle_name: bwstod}\n"
            "- {tag_id: 402, tag_type: Vehicle, vehicle_name: null}\n"
            "- {tag_id: 308, tag_type: Localization}\n")
    table = parse_tag_database(text)
    assert table == {401: Vehicle("bwstod", 2), 402: Vehicle("autobot03", 3)}


def test_models_and_own_mounts_give_each_vehicle_its_tag_mount():
    text = ("401: {name: bwstod, model: DB21}\n"
            "402: {name: duckie12, number: 12, mount: {x: -0.05, height: 0.11}}\n"
            "403: autobot04\n")
    mapping = TagMapping(parse_tag_database(text))
    default = TagMount()
    assert mapping.vehicle_for(401).tag_mount(default) == MOUNTS["DB21"]
    assert MOUNTS["DB21"].x == pytest.approx(-0.084) and MOUNTS["DB21"].height == pytest.approx(0.12)
    assert mapping.vehicle_for(402).tag_mount(default) == TagMount(x=-0.05, height=0.11)
    assert mapping.vehicle_for(402).number == 12
    assert mapping.vehicle_for(403).tag_mount(default) is default
    with pytest.raises(TagMappingError, match="unknown model"):
        parse_tag_database("401: {name: a, model: DB99}\n")


def test_bots_a_database_gives_no_tag_of_their_own_are_named():
    """Beyond a database (or the convention's autobot40) a bot's fallback tag 399 + N is another
    vehicle's or nobody's: the simulator must refuse such a bot, not run it unseen."""
    assert TagMapping().untagged([1, 40, 41, 100]) == [41, 100]
    fleet = load_tag_mapping(os.path.join(os.path.dirname(__file__), "..", "..", "config", "sim_fleet.yaml"))
    assert fleet.untagged(range(1, 101)) == [] and fleet.untagged([101]) == [101]
    assert fleet.tag_for_number(41) == 500 and fleet.bot_for(500) == 41
    small = TagMapping({400: {"name": "bwstod"}, 401: {"name": "duckie12"}})
    assert small.untagged([1, 2, 3]) == [3]
