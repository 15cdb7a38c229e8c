# placeholder: tricam-view (issue 7)
