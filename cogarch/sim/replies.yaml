# What simulated people say to the robot, in varied everyday wording: one variant is drawn
# per answer (the world's dialogue random stream, so a seed gives the same words). Keys are
# those of cogarch/sim/dialogue_behaviour.py DEFAULT_REPLIES plus dont_know, confirm_yes,
# confirm_no and not_yours. Fields: {n} digits, {word} "two", {ordinal} "second", {nth}
# "2nd" (floor 0 reads "ground" for {ordinal} and {nth}).
# Written for the simulator, independently of the tests' corpus (tests/data/elevator_replies.tsv).
greet: ["Hello robot!", "Hi there!", "Oh, hello.", "Hey, a robot!", "Good morning."]
attention: ["Hello robot!", "Hey robot, over here!", "Hi! Are you lost?", "Hello there, robot."]
farewell: ["Goodbye!", "Bye!", "See you.", "Take care.", "You're welcome."]
ask_floor:
  - "This is floor {n}."
  - "Floor {word}."
  - "It's the {ordinal} floor."
  - "{nth} floor."
  - "We're on {word}."
  - "This is the {ordinal} floor."
  - "It's {word}."
  - "Level {n}."
  - "We are on the {ordinal} floor now."
  - "Floor number {word}."
  - "I think it's {word}."
  - "{word}, I believe."
  - "Um, {word}?"
  - "The display says {n}."
ask_floor.ground:
  - "Ground floor."
  - "This is the ground floor."
  - "We're at the ground floor."
  - "The lobby."
  - "Ground, I think."
press_button:
  - "Sure, I pressed the button for floor {n}."
  - "No problem, done."
  - "Okay, floor {word}, there you go."
  - "Of course."
  - "Yes, I've pressed it."
  - "There you go."
  - "Sure thing."
  - "Alright, pressed."
  - "Yep, done."
  - "Happy to help. It's pressed."
press_button.no_floor: ["Which floor do you want?", "Sure, which floor?", "Where to?"]
press_button.out_of_reach: ["Sorry, I can't reach the buttons from here.",
                            "I can't reach them, sorry.", "Sorry, the buttons are too far."]
press_button.walk: ["Sure, I'll go and press it.", "Okay, one moment, I'll press it.",
                    "No problem, I'll go and press it."]
call_elevator:
  - "Sure, I called the elevator."
  - "No problem, it's on its way."
  - "Okay, I pressed it."
  - "Done, it's coming."
  - "Of course, there you go."
  - "Sure thing."
make_way: ["Sure, go ahead.", "Oh, sorry, go ahead.", "Of course.", "Okay, I'll move.",
           "No problem."]
refuse:
  - "No, sorry."
  - "Sorry, I can't."
  - "I'd rather not."
  - "Not now, I'm busy."
  - "Leave me alone."
  - "Nope."
  - "I'm in a hurry, sorry."
  - "Do it yourself."
dont_know:
  - "No idea, sorry."
  - "I don't know."
  - "No one knows which floor this is."
  - "I lost count, sorry."
  - "I can't tell."
  - "Not a clue."
  - "I wasn't paying attention."
confirm_yes: ["Yes.", "Yes, that's right.", "Correct.", "Yep.", "That's right.", "Yes, {word}."]
confirm_no: ["No, {word}.", "No, I said {word}.", "No, it's the {ordinal} floor.",
             "No, floor {n}."]
not_yours: ["Not yours yet.", "This isn't your floor, it's a later one.",
            "Not this one, the next one."]
