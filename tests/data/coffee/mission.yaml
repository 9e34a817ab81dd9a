# Bring alice a coffee: the planner finds move, then hand_over.
mission: coffee
domain: [topological_navigation, coffee.pddl]
activate: [people_detector]       # track people for the whole mission
navigation: nav.yaml              # Nav2-style parameters (cogarch mission --navigation overrides)
actions:
  hand_over: {timeout: 40}        # HandOverAction(timeout=40), checked against its constructor
states:
  deliver:
    goals: "(served alice)"
    say: "I am bringing a coffee"
    transitions:
      - on: reached
        to: succeeded
      - on: failed
        to: failed
      - after: 120s
        to: failed
  succeeded: {final: true}
  failed: {final: true}
