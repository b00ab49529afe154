# Copyright 2026 The sensor_placement_ros authors
#
# Licensed under the Apache License, Version 2.0 (the "License");
# you may not use this file except in compliance with the License.
# You may obtain a copy of the License at
#
#     http://www.apache.org/licenses/LICENSE-2.0
#
# Unless required by applicable law or agreed to in writing, software
# distributed under the License is distributed on an "AS IS" BASIS,
# WITHOUT WARRANTIES OR CONDITIONS OF ANY KIND, either express or implied.
# See the License for the specific language governing permissions and
# limitations under the License.

"""
The launch file names what exists: the package, its console script, its parameter file.

``launch`` and ``launch_ros`` are not on PyPI, so the file cannot run here; these checks read
its syntax tree instead (``ros2 launch`` imports the same file), and the colcon test checks
that it is installed where ``ros2 launch`` looks.  What the node does with the parameter file
under a namespace is tested with a real node in test_node.py.
"""

import ast
import configparser
from pathlib import Path
import re
import xml.etree.ElementTree as ElementTree

REPO = Path(__file__).resolve().parents[1]
LAUNCH_FILE = REPO / 'launch' / 'placement_node.launch.py'


def _calls(tree: ast.AST, name: str) -> list:
    """Return the calls of ``name`` (a plain name) in ``tree``."""
    return [node for node in ast.walk(tree) if isinstance(node, ast.Call)
            and isinstance(node.func, ast.Name) and node.func.id == name]


def _keywords(call: ast.Call) -> dict:
    return {keyword.arg: keyword.value for keyword in call.keywords}


def _string(node: ast.AST, constants: dict) -> str:
    """Return the string a constant or a module-level name stands for."""
    if isinstance(node, ast.Name):
        return constants[node.id]
    return ast.literal_eval(node)


def _module_constants(tree: ast.Module) -> dict:
    return {target.id: ast.literal_eval(statement.value)
            for statement in tree.body if isinstance(statement, ast.Assign)
            for target in statement.targets if isinstance(target, ast.Name)
            and isinstance(statement.value, ast.Constant)}


def _console_scripts() -> set:
    tree = ast.parse((REPO / 'setup.py').read_text(encoding='utf-8'))
    for call in _calls(tree, 'setup'):
        entry_points = ast.literal_eval(_keywords(call)['entry_points'])
        return {line.split('=')[0].strip() for line in entry_points['console_scripts']}
    raise AssertionError('setup() not found in setup.py')


def test_the_launch_file_starts_the_package_console_script_with_its_parameter_file():
    tree = ast.parse(LAUNCH_FILE.read_text(encoding='utf-8'))
    constants = _module_constants(tree)
    functions = [node.name for node in tree.body if isinstance(node, ast.FunctionDef)]
    assert 'generate_launch_description' in functions

    package = ElementTree.parse(REPO / 'package.xml').getroot().findtext('name')
    (node,) = _calls(tree, 'Node')
    options = _keywords(node)
    assert _string(options['package'], constants) == package
    assert _string(options['executable'], constants) in _console_scripts()
    assert _string(options['name'], constants) == 'placement_node'

    # The default parameter file is <share>/config/placement_node.yaml of this package.
    (default_params,) = _calls(tree, 'PathJoinSubstitution')
    (parts,) = default_params.args
    (share, *relative) = parts.elts
    assert _string(share.args[0], constants) == package
    assert (REPO.joinpath(*[_string(part, constants) for part in relative])).is_file()

    # Every LaunchConfiguration it reads is declared, with a description.
    declared = {_string(call.args[0], constants): _keywords(call)
                for call in _calls(tree, 'DeclareLaunchArgument')}
    used = {_string(call.args[0], constants) for call in _calls(tree, 'LaunchConfiguration')}
    assert used == set(declared) == {'namespace', 'params_file', 'use_sim_time', 'log_level'}
    assert all(_string(options['description'], constants) for options in declared.values())

    # use_sim_time reaches the node as a parameter (after the file, so the argument wins).
    (files, overrides) = options['parameters'].elts
    assert _string(files.args[0], constants) == 'params_file'
    (key,) = overrides.keys
    (value,) = overrides.values
    assert _string(key, constants) == 'use_sim_time'
    assert _string(value.args[0], constants) == 'use_sim_time'
    assert _string(declared['use_sim_time']['default_value'], constants) == 'false'

    # namespace names the node's namespace, log_level follows rcl's --log-level.
    (namespace,) = options['namespace'].args
    assert _string(namespace, constants) == 'namespace'
    (flag, level) = options['ros_arguments'].elts
    assert _string(flag, constants) == '--log-level'
    assert _string(level.args[0], constants) == 'log_level'
    assert _string(declared['log_level']['default_value'], constants) == 'info'


def test_the_launch_file_is_installed_and_its_dependencies_declared():
    data_files = (REPO / 'setup.py').read_text(encoding='utf-8')
    assert re.search(r"for _directory in \('config', 'launch'\)", data_files)
    depends = {element.text for element in
               ElementTree.parse(REPO / 'package.xml').getroot().iter('exec_depend')}
    assert {'launch', 'launch_ros'} <= depends
    # setup.cfg installs console scripts where ros2 run / launch_ros look for them.
    config = configparser.ConfigParser()
    config.read(REPO / 'setup.cfg')
    assert config['install']['install_scripts'] == '$base/lib/sensor_placement_ros'


def test_the_readme_launch_command_uses_the_declared_arguments():
    readme = (REPO / 'README.md').read_text(encoding='utf-8')
    commands = re.findall(r'ros2 launch sensor_placement_ros (\S+)((?: \w+:=\S+)*)', readme)
    assert commands
    tree = ast.parse(LAUNCH_FILE.read_text(encoding='utf-8'))
    constants = _module_constants(tree)
    declared = {_string(call.args[0], constants)
                for call in _calls(tree, 'DeclareLaunchArgument')}
    for file_name, arguments in commands:
        assert file_name == LAUNCH_FILE.name
        assert {argument.split(':=')[0] for argument in arguments.split()} <= declared
